"""Intents of user turns: what the person at the terminal is asking for.

The intent names are fixed so that evaluations can name them (see ``docs/dialogue.md``). This
parser covers the control and question intents every scenario shares; scenario vocabularies
ground named things (regions, exits) into slots.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

_WORD = re.compile(r"[a-z0-9']+")


@dataclass(frozen=True)
class Intent:
    """A parsed user turn.

    Attributes:
        name: One of :data:`INTENTS`, or ``"unknown"``.
        slots: Grounded entities, e.g. ``{"region": "kitchen"}``.
        text: The text as typed.
    """

    name: str
    slots: dict[str, str] = field(default_factory=dict)
    text: str = ""


INTENTS = ("why", "where_are_you", "help", "repeat", "quit", "yes", "no")

_PATTERNS: tuple[tuple[str, re.Pattern[str]], ...] = (
    ("quit", re.compile(r"^(quit|exit|bye|goodbye|q|stop the session|end( the)? session)$")),
    ("help", re.compile(r"^(help|\?|h|what can i (say|ask|do)|commands|options)\b")),
    ("repeat", re.compile(r"^(repeat|again|say (that|it) again|pardon|come again|what did you (just )?say)\b")),
    ("where_are_you", re.compile(r"^(where (are|is|am) (you|he|she|they|the evacuee|i|we))\b")),
    ("why", re.compile(r"^(why|how come|what for|explain( (that|yourself|why))?$|reason)\b")),
    ("yes", re.compile(r"^(yes|y|yeah|yep|sure|ok|okay|correct|right)$")),
    ("no", re.compile(r"^(no|n|nope|nah|wrong|not really)$")),
)


def normalise(text: str) -> str:
    """Lower-case, keep word characters and question marks, collapse spaces."""
    words = _WORD.findall(text.lower().replace("?", " ? "))
    joined = " ".join(words)
    return "?" if not joined and "?" in text else joined


def parse(text: str) -> Intent:
    """Return the intent of a user turn; anything unrecognised is ``unknown``, never an error.

    Example:
        >>> parse("Why did you say that?").name
        'why'
    """
    norm = normalise(text)
    for name, pattern in _PATTERNS:
        if pattern.search(norm):
            return Intent(name, {}, text)
    return Intent("unknown", {}, text)
