"""Typed moves for the RARE scenarios: colour-Sudoku moves and gridworld directions.

``parse_sudoku_move`` understands "stage red" (also pick, take, choose, or just "red"), an
optional target cell ("stage red at 2 3", "at row 2 column 3"), "place" / "put it down",
"place red" (stage and place at once), "return" / "put it back", and "wait". A colour word that
is not a colour of the board gives a :class:`MoveError`, so the session can say what the colours
are; text that is not a move at all gives None, and the session tries the shared intents next.
"""

from __future__ import annotations

import difflib
import re
from dataclasses import dataclass

from coachbot.dialogue.intents import MAX_DIGITS, normalise
from coachbot.dialogue.search_moves import parse_direction
from coachbot.dialogue.vocabulary import FUZZY_CUTOFF


@dataclass(frozen=True)
class SudokuMove:
    """A parsed Sudoku move.

    Attributes:
        kind: ``stage``, ``place`` (the staged block), ``stage_place`` ("place red"), ``return`` or ``wait``.
        colour: Colour index for ``stage`` and ``stage_place``.
        cell: 0-based (row, col) if the player named one.
    """

    kind: str
    colour: int | None = None
    cell: tuple[int, int] | None = None


@dataclass(frozen=True)
class MoveError:
    """A move that cannot be made as said: ``reason`` is ``unknown_colour`` (``word`` is not a
    colour of the board) or ``no_colour`` ("stage" without saying which)."""

    reason: str
    word: str


_STAGE = ("stage", "pick", "take", "choose", "select", "grab", "pick up")
_PLACE = ("place", "put", "drop", "play", "set")
_RETURN = re.compile(r"^(return( it| the block)?|put it back|back|undo|cancel|take it back|give it back)$")
_PLACE_STAGED = re.compile(r"^(place|put|drop|play|set)( it)?( down| there)?$|^put it down$")
_WAIT = re.compile(r"^(wait|pass|skip|hold on)$")
_CELL = re.compile(r"\s+(?:at|in|on|to)\s+(?:row\s+)?(\d+)\s*(?:column\s+|col\s+)?(\d+)$")
_ODD_NUMBER = re.compile(r"(?<![\w.])(?:[-+]\d+(?:[.,]\d+)?|\d+[.,]\d+)")
_BEFORE_CELL = re.compile(r"\b(?:at|in|on|to|into)\b", re.I)
_QUESTION = re.compile(r"^(what do(es)? (you think )?(i|the player|they|he|she|the agent|it) know|what am i missing"
                       r"|guess|your guess|belief|what do you think)\b")


def parse_question(text: str) -> str | None:
    """``guess`` for "what do you think I know?" and similar; None otherwise."""
    return "guess" if _QUESTION.search(normalise(text)) else None


def parse_sudoku_move(text: str, colours: tuple[str, ...], letters: str = "") -> SudokuMove | MoveError | None:
    """Parse a typed Sudoku move.

    Example:
        >>> names = ("red", "orange", "yellow", "green", "blue", "purple")
        >>> parse_sudoku_move("Stage red at 6 6", names)
        SudokuMove(kind='stage', colour=0, cell=(5, 5))
        >>> parse_sudoku_move("place", names).kind, parse_sudoku_move("pick magenta", names).reason
        ('place', 'unknown_colour')
    """
    norm = normalise(text).replace("?", "").strip()
    if not norm:
        return None
    first, _, after = norm.partition(" ")
    norm = f"{_verb_typo(first)} {after}".strip()  # "stgae red", "palce"
    if _RETURN.match(norm):
        return SudokuMove("return")
    if _WAIT.match(norm):
        return SudokuMove("wait")
    if _PLACE_STAGED.match(norm):
        return SudokuMove("place")
    cell = None
    m = _CELL.search(norm)
    if m:
        # a number too long for int() names no cell on any board: it stays far off the board
        cell = tuple(int(g) - 1 if len(g) <= MAX_DIGITS else 10**MAX_DIGITS for g in m.group(1, 2))
        norm = norm[:m.start()].strip()
    words = norm.split()
    if not words:
        return None
    kind, rest = None, words
    for verb in sorted(_STAGE, key=len, reverse=True):
        vw = verb.split()
        if words[:len(vw)] == vw:
            kind, rest = "stage", words[len(vw):]
            break
    if kind is None and words[0] in _PLACE:
        kind, rest = "stage_place", words[1:]
    if rest[:1] in (["a"], ["the"]):
        rest = rest[1:]
    if rest[-1:] in (["block"], ["one"]):
        rest = rest[:-1]
    if kind is None:
        # A bare colour name stages it; bare letters do not ("y" is also "yes").
        if len(rest) == 1 and _colour(rest[0], colours, "") is not None:
            return SudokuMove("stage", _colour(rest[0], colours, ""), cell)
        return None
    # normalising would read "-1" as 1 and "2.5" as two words; only the colour's part counts ("at 1,2" is a cell)
    odd = _ODD_NUMBER.search(_BEFORE_CELL.split(text, maxsplit=1)[0])
    if kind is not None and odd:
        return MoveError("unknown_colour", odd.group(0))
    if not rest:
        return MoveError("no_colour", "")
    if len(rest) != 1:
        return MoveError("unknown_colour", " ".join(rest))
    colour = _colour(rest[0], colours, letters, fuzzy=True)
    if colour is None:
        return MoveError("unknown_colour", rest[0])
    return SudokuMove(kind, colour, cell)


def _verb_typo(word: str) -> str:
    """A one-word staging or placing verb with two letters swapped ("stgae", "palce"): the verb;
    the first letter kept, as the question words' correction does (:mod:`coachbot.dialogue.intents`).

    Example:
        >>> _verb_typo("stgae"), _verb_typo("palce"), _verb_typo("stage"), _verb_typo("steak")
        ('stage', 'place', 'stage', 'steak')
    """
    verbs = [v for v in (*_STAGE, *_PLACE) if " " not in v]
    if word in verbs or len(word) < 4:
        return word
    near = [v for v in verbs if len(v) == len(word) and v[0] == word[0] and sorted(v) == sorted(word)]
    return near[0] if len(near) == 1 else word


def _colour(word: str, colours: tuple[str, ...], letters: str, *, fuzzy: bool = False) -> int | None:
    """The colour ``word`` names. After a verb (``fuzzy``) also a colour number, 1-based ("stage 5"),
    and a typo ("stage rde"): two letters swapped, or a close spelling (the vocabulary's fuzzy
    threshold); a bare word never, so "read", "blur" or "5" on their own are not moves."""
    names = [c.lower() for c in colours]
    if word in names:
        return names.index(word)
    if len(word) == 1 and letters and word.upper() in letters:
        return letters.index(word.upper())
    if not fuzzy:
        return None
    if word.isdigit():  # "stage 5": colours by number, as the TUI's keys and the questions have them
        if len(word) > MAX_DIGITS or not word.isdecimal():  # huge, or "²" (a digit int() refuses)
            return None
        return int(word) - 1 if 1 <= int(word) <= len(names) else None
    if len(word) < 3 or not word.isalpha():
        return None
    swapped = [n for n in names if len(n) == len(word) and n[0] == word[0] and sorted(n) == sorted(word)]
    if len(swapped) == 1:
        return names.index(swapped[0])
    close = difflib.get_close_matches(word, names, n=2, cutoff=FUZZY_CUTOFF)
    return names.index(close[0]) if close else None


_STAY = ("stay", "wait", "stay put", "stop")


def parse_grid_move(text: str) -> str | None:
    """The gridworld action named by ``text`` (``north``, ``south``, ``east``, ``west``, ``stay``) or None.

    Example:
        >>> parse_grid_move("go left"), parse_grid_move("North!"), parse_grid_move("why")
        ('west', 'north', None)
    """
    norm = normalise(text).replace("?", "").strip()
    if norm in _STAY:
        return "stay"
    return parse_direction(norm, letters=False)
