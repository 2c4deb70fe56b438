"""Typed moves for the search games: "north", "n", "go east", "dig", "defuse", "follow".

:func:`parse_move` returns the action a chat line asks for, or None when the line is not a move
(it is then handed to the shared intents: why, help, quit...). Single letters n/s/e/w are
directions here, so in these games "n" means north, not "no".
"""

from __future__ import annotations

import re
from dataclasses import dataclass

_DIRECTIONS = {
    "north": "north", "up": "north", "upwards": "north",
    "south": "south", "down": "south", "downwards": "south",
    "east": "east", "right": "east",
    "west": "west", "left": "west",
}
_LETTERS = {"n": "north", "s": "south", "e": "east", "w": "west"}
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
    direction = parse_direction(norm)
    return Move("move", direction) if direction else None


def parse_direction(text: str, *, letters: bool = True) -> str | None:
    """The compass direction a line names ("go up", "move to the east", "left please"), or None.

    Shared by the search games and the RARE gridworld (:func:`coachbot.dialogue.moves.parse_grid_move`),
    which passes ``letters=False``: there "n" stays "no".

    Example:
        >>> parse_direction("Move towards the East!"), parse_direction("n"), parse_direction("n", letters=False)
        ('east', 'north', None)
    """
    norm = " ".join(re.findall(r"[a-z]+", text.lower()))
    if _PREFIX.match(norm + " "):
        norm = _PREFIX.sub("", norm + " ").strip()
    norm = re.sub(r"^(one|a) (square|step) ", "", norm)
    norm = re.sub(r" (please|now|one|square|step)$", "", norm)
    return _DIRECTIONS.get(norm) or (_LETTERS.get(norm) if letters else None)


def looks_like_move(text: str) -> bool:
    """True for a line that starts like a move ("go banana") but is not one, to answer it as such."""
    words = re.findall(r"[a-z]+", text.lower())
    return bool(words) and words[0] in MOVE_VERBS


_PERCENT = re.compile(r"(\d+(?:\.\d+)?)\s*(%|percent|per cent)")

#: Situations named without a number, first match wins ("next to a found one" before "found").
_SITUATIONS: tuple[tuple[str, re.Pattern[str]], ...] = tuple((name, re.compile(p)) for name, p in (
    ("near_found", r"\b(next to|beside|near|by|around|adjacent to)\b.*\b(found|defused|dug|a|the)\b"),
    ("unscanned", r"\b(unscanned|unsearched|unexplored|not (been )?(scanned|searched)|no drone)\b"),
    ("settled", r"\b(already (defused|dug|searched)|defused|dug|settled|cleared)\b"),
    ("scanned", r"\b(scanned|searched|explored)\b"),
    ("hot", r"\b(hot|likely|probable|promising)\b"),
    ("here", r"\b(here|where i am|where i stand|right now|now)\b"),
))
_ABOVE = re.compile(r"\b(above|over|more than|at least|greater than|higher than|bigger than|or more|hot|likely)\b")
_BELOW = re.compile(r"\b(below|under|less than|lower than|at most|or less)\b")


def parse_situation(text: str) -> tuple[str, float] | None:
    """The search-state situation a "what do you do when ...?" line describes, or None.

    Returns ``(kind, level)``: ``at_least`` / ``under`` with a probability ("a square is above 50%"),
    ``near_found`` ("next to a found mine"), ``unscanned``, ``scanned``, ``settled``, ``hot``
    ("on a likely square") or ``here`` ("where I am now"); ``level`` is 0 where it means nothing.

    Example:
        >>> parse_situation("what do you do when a square is above 50%?"), parse_situation("when I'm next to a mine")
        (('at_least', 0.5), ('near_found', 0.0))
    """
    t = text.lower()
    m = _PERCENT.search(t)
    if m:
        level = float(m.group(1)) / 100
        return ("under", level) if _BELOW.search(t) else ("at_least", level)
    return next(((name, 0.0) for name, pattern in _SITUATIONS if pattern.search(t)), None)
