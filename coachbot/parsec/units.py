"""Numbers with units for lifted parameters: "30 cm", "a foot", "half a metre", "about 40 centimetres".

A lifted type's unit is its base unit: ``cm`` for distances, ``degrees`` for angles. Quantities
are converted to it. A bare number ("30") is taken in the base unit. Hedges ("about", "at least",
"roughly", "or so") are ignored; the number nearest before the unit is the one meant.

Example:
    >>> parse_quantity("half a metre", "cm")
    50.0
    >>> parse_quantity("about 40 centimetres", "cm")
    40.0
    >>> round(parse_quantity("a foot", "cm"), 2)
    30.48
    >>> ground("3 km", "cm", 1, 150)
    (None, 'out_of_range', 300000.0)
"""

from __future__ import annotations

import math
import re

#: Base unit -> spelling -> factor to the base unit.
UNITS: dict[str, dict[str, float]] = {
    "cm": {
        "mm": 0.1, "millimetre": 0.1, "millimetres": 0.1, "millimeter": 0.1, "millimeters": 0.1,
        "cm": 1.0, "cms": 1.0, "centimetre": 1.0, "centimetres": 1.0, "centimeter": 1.0, "centimeters": 1.0,
        "m": 100.0, "metre": 100.0, "metres": 100.0, "meter": 100.0, "meters": 100.0,
        "km": 100000.0, "kilometre": 100000.0, "kilometres": 100000.0, "kilometer": 100000.0,
        "kilometers": 100000.0,
        "inch": 2.54, "inches": 2.54, '"': 2.54,
        "ft": 30.48, "foot": 30.48, "feet": 30.48, "'": 30.48,
        "yd": 91.44, "yard": 91.44, "yards": 91.44,
    },
    "degrees": {
        "deg": 1.0, "degs": 1.0, "degree": 1.0, "degrees": 1.0, "°": 1.0,
        "rad": 180.0 / math.pi, "rads": 180.0 / math.pi, "radian": 180.0 / math.pi, "radians": 180.0 / math.pi,
    },
}

_SMALL = {
    "zero": 0, "one": 1, "two": 2, "three": 3, "four": 4, "five": 5, "six": 6, "seven": 7, "eight": 8,
    "nine": 9, "ten": 10, "eleven": 11, "twelve": 12, "thirteen": 13, "fourteen": 14, "fifteen": 15,
    "sixteen": 16, "seventeen": 17, "eighteen": 18, "nineteen": 19, "twenty": 20, "thirty": 30,
    "forty": 40, "fifty": 50, "sixty": 60, "seventy": 70, "eighty": 80, "ninety": 90, "couple": 2,
}
_FRACTIONS = {"half": 0.5, "quarter": 0.25}
_ARTICLES = {"a", "an"}
_TOKEN = re.compile(r"(?<![\w.])[-+]?\d+(?:\.\d+)?(?:/\d+)?|[a-z]+|°|'|\"")


def _tokens(text: str) -> list[str]:
    return _TOKEN.findall(text.lower().replace("−", "-").replace(",", "."))


def _literal(tok: str) -> float | None:
    try:
        if "/" in tok:
            num, den = tok.split("/")
            return float(num) / float(den)
        return float(tok)
    except (ValueError, ZeroDivisionError):
        return None


def _words_number(words: list[str]) -> float | None:
    """``["two", "and", "a", "half"]`` -> 2.5, ``["half", "a"]`` -> 0.5, ``["a"]`` -> 1; None if no number."""
    total, frac, seen, article = 0.0, 0.0, False, False
    for w in words:
        if w in _SMALL:
            if article:  # "a couple", "a twenty": the article is not a one
                total = 0.0
            total, seen, article = total + _SMALL[w], True, False
        elif w == "hundred":
            total, seen, article = max(total, 1.0) * 100, True, False
        elif w in _FRACTIONS:
            if article and total == 1.0:  # "a half" is a half, not one and a half
                total = 0.0
            frac, seen, article = frac + _FRACTIONS[w], True, False
        elif w in _ARTICLES:
            if not seen:
                total, seen, article = 1.0, True, True
    return total + frac if seen else None


def _number_before(toks: list[str]) -> float | None:
    """The number phrase right before a unit (``toks`` ends where the unit starts), or None."""
    last = _literal(toks[-1]) if toks else None
    if last is not None:
        sign = -1.0 if len(toks) > 1 and toks[-2] in ("minus", "negative") else 1.0
        return sign * last
    run: list[str] = []
    for tok in reversed(toks):  # "two and a half", "half a", "a"
        if tok in _SMALL or tok in _FRACTIONS or tok in _ARTICLES or tok in ("and", "of", "hundred"):
            run.insert(0, tok)
        else:
            break
    return _words_number(run)


def parse_quantity(text: str, base: str) -> float | None:
    """The quantity in ``text`` converted to ``base`` (``"cm"`` or ``"degrees"``); None if there is none.

    Raises:
        KeyError: ``base`` is not a known base unit.
    """
    units = UNITS[base]
    toks = _tokens(text)
    others = {t for b, spellings in UNITS.items() if b != base for t in spellings if t not in units}
    if any(t in others and _number_before(toks[:i]) is not None for i, t in enumerate(toks)):
        return None  # a quantity of another kind ("30 cm" for an angle)
    for i, tok in enumerate(toks):
        if tok in units:
            number = _number_before(toks[:i])
            if number is None:
                continue
            if toks[i + 1:i + 4] == ["and", "a", "half"]:
                number += 0.5
            return number * units[tok]
    for i, tok in enumerate(toks):  # a bare number is in the base unit
        lit = _literal(tok)
        if lit is not None:
            return (-1.0 if i > 0 and toks[i - 1] in ("minus", "negative") else 1.0) * lit
    if any(t in _SMALL or t in _FRACTIONS for t in toks):
        return _words_number([t for t in toks if t in _SMALL or t in _FRACTIONS or t in _ARTICLES or t == "hundred"])
    return None


def stated_quantity(text: str, base: str) -> float | None:
    """A quantity that ``text`` states with a unit word of ``base`` ("keep 40 cm away", "about a foot").

    Stricter than :func:`parse_quantity`: a bare number, or a unit with no number before it ("a
    few inches"), is not a stated quantity, so an explanation's other numbers are left alone.

    Example:
        >>> stated_quantity("keep the cup at least 40 cm from me", "cm"), stated_quantity("it came within inches", "cm")
        (40.0, None)
        >>> round(stated_quantity("leave about a foot of space", "cm"), 2), stated_quantity("step 2 was bad", "cm")
        (30.48, None)
    """
    units = {u: f for u, f in UNITS[base].items() if u.isalpha() or u == "°"}
    toks = _tokens(text)
    for i, tok in enumerate(toks):
        if tok in units:
            number = _number_before(toks[:i])
            if number is not None:
                return number * units[tok]
    return None


def ground(text: str, base: str, minimum: float | None, maximum: float | None) -> tuple[float | None, str | None, float | None]:
    """Parse and range-check a lifted value.

    Returns:
        ``(value, None, value)`` when it is fine; ``(None, "unparsed", None)`` when there is no
        number; ``(None, "out_of_range", parsed)`` when it is outside ``[minimum, maximum]``.
    """
    value = parse_quantity(text, base)
    if value is None:
        return None, "unparsed", None
    if (minimum is not None and value < minimum) or (maximum is not None and value > maximum):
        return None, "out_of_range", value
    return value, None, value
