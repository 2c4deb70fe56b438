"""Typed moves for the search games: "north", "n", "go east", "dig", "defuse", "follow".

:func:`parse_move` returns the action a chat line asks for, or None when the line is not a move
(it is then handed to the shared intents: why, help, quit...). Single letters n/s/e/w are
directions here, so in these games "n" means north, not "no".
"""

from __future__ import annotations

import re
from dataclasses import dataclass

_DIRECTIONS = {
    "north": "north", "n": "north", "up": "north",
    "south": "south", "s": "south", "down": "south",
    "east": "east", "e": "east", "right": "east",
    "west": "west", "w": "west", "left": "west",
}
_GOAL_WORDS = {"dig", "defuse", "disarm", "open", "d", "dig here", "defuse here", "defuse it", "dig it"}
_FOLLOW_WORDS = {"follow", "next", "go", "ok go", "follow the plan", "do it", "as you say", "f"}
_PREFIX = re.compile(r"^(please |then |and )*(go|move|walk|head|step|going)( to( the)?| towards?( the)?)? ")
MOVE_VERBS = ("go", "move", "walk", "head", "step")


@dataclass(frozen=True)
class Move:
    """A parsed move: ``kind`` is ``move`` (with ``direction``), ``goal`` or ``follow``."""

    kind: str
    direction: str = ""


def parse_move(text: str) -> Move | None:
    """The move a chat line asks for, if it is one.

    Example:
        >>> parse_move("Go East!"), parse_move("n"), parse_move("defuse"), parse_move("why?")
        (Move(kind='move', direction='east'), Move(kind='move', direction='north'), Move(kind='goal', direction=''), None)
    """
    norm = " ".join(re.findall(r"[a-z]+", text.lower()))
    if not norm:
        return None
    if norm in _GOAL_WORDS:
        return Move("goal")
    if norm in _FOLLOW_WORDS:
        return Move("follow")
    if _PREFIX.match(norm + " "):
        norm = _PREFIX.sub("", norm + " ").strip()
    norm = re.sub(r"^(one|a) (square|step) ", "", norm)
    norm = re.sub(r" (please|now|one|square|step)$", "", norm)
    if norm in _DIRECTIONS:
        return Move("move", _DIRECTIONS[norm])
    return None


def looks_like_move(text: str) -> bool:
    """True for a line that starts like a move ("go banana") but is not one, to answer it as such."""
    words = re.findall(r"[a-z]+", text.lower())
    return bool(words) and words[0] in MOVE_VERBS
