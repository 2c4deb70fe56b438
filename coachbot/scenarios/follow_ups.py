"""The follow-ups every scenario answers the same way (plain by default, numbers on request).

- ``details`` ("details", "how do you know?", "show me the numbers"): the figures behind the coach's
  last explained line. Its plain line came from a key ``K``; the dialogue files give ``K_details``,
  the same with its numbers, which :meth:`~coachbot.dialogue.templates.Templates.render` filled at
  the same time (:attr:`~coachbot.dialogue.templates.Templates.last_details`).
- ``thanks``: a short reply, nothing else changes.
- ``rules``: the task's rules, from ``rules_<scenario>`` (or ``rules``) in the scenario's dialogue file.
- ``meaning`` ("what does ! mean?"): the mark's meaning, from ``mark_<name>`` in the scenario's
  dialogue file (:data:`MARK_NAMES` names the marks), or where to look when it has none.
- ``where_goal`` ("where is the mine?"): answered by the search games (their belief map); elsewhere
  the map is pointed at.

A scenario's questions module lists :data:`FOLLOW_UP_INTENTS` in its ``HANDLED`` and passes them
here (``answer``), so no session's dispatch changes. A session ``s`` is any
:class:`~coachbot.scenarios.answers.Speaker` that also names its ``scenario``.
"""

from __future__ import annotations

import re

from coachbot.dialogue.intents import FOLLOW_UP_INTENTS, Intent
from coachbot.scenarios.answers import Speaker

__all__ = ["FOLLOW_UP_INTENTS", "MARK_NAMES", "answer", "mark_key"]

#: What the answers here read of a session beyond the Speaker.
USES = ("scenario",)

#: Map marks -> the name their dialogue key uses (``mark_bang`` for "!").
MARK_NAMES = {
    "!": "bang", "○": "circle", "o": "circle", "#": "hash", "@": "at", "x": "x", "?": "question", "·": "dot_small",
    ".": "dot_small", "*": "star", "█": "wall", "✓": "check", "░": "warned", "=": "stairs", "+": "plus",
    "▶": "hand", "e": "exit", "f": "fire", "g": "goal", "d": "drone", "c": "cup", "b": "bowl", "l": "laptop",
    "↑": "arrow", "↓": "arrow", "←": "arrow", "→": "arrow", "arrow": "arrow", "arrows": "arrow",
    "colour": "colour", "colours": "colour", "color": "colour", "colors": "colour", "heat": "colour",
}


def answer(s: Speaker, intent: Intent) -> None:
    """Answer one of :data:`FOLLOW_UP_INTENTS` for session ``s``."""
    name = intent.name
    t = s.templates
    if name == "details":
        last = t.last_details
        if last is None:
            s.say("details_none", intent=name)
        else:
            s.say("details", intent=name, figures=last[1])
    elif name == "thanks":
        s.say("thanks_reply", intent=name)
    elif name == "rules":
        key = _scenario_key(s, "rules")
        s.say(key if key is not None else "rules_none", intent=name)
    elif name == "meaning":
        mark = intent.slots.get("symbol", "")
        key = mark_key(s, mark)
        if key is not None:
            s.say(key, intent=name, mark=mark, **_words(s))
        elif mark:
            s.say("mark_unknown", intent=name, mark=mark)
        else:
            s.say("mark_which", intent=name)
    else:  # where_goal, in a scenario with nothing hidden to find
        s.say("where_goal_map", intent=name)


def mark_key(s: Speaker, mark: str) -> str | None:
    """The dialogue key saying what ``mark`` means in ``s``'s scenario, or None."""
    words = mark.strip().lower()
    names = [MARK_NAMES.get(words, "")]
    names += [MARK_NAMES.get(w, w) for w in re.findall(r"[a-z]+", words)]
    for n in filter(None, names):
        for key in (f"mark_{s.scenario.replace('-', '_')}_{n}", f"mark_{n}"):
            if s.templates.has(key):
                return key
    return None


def _words(s: Speaker) -> dict[str, str]:
    # The search games name their target and goal action ("mine", "defuse"); others have none.
    return {k: str(v) for k, v in (("target", getattr(s, "target_word", None)), ("goal", getattr(s, "goal", None)))
            if isinstance(v, str)}


def _scenario_key(s: Speaker, stem: str) -> str | None:
    for key in (f"{stem}_{s.scenario.replace('-', '_')}", stem):
        if s.templates.has(key):
            return key
    return None
