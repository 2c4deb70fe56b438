"""SPEAR's phrase building: predicate phrases, composite joiners and readable lists.

Every word comes from a :class:`Phrasebook` the caller passes in (the SPEAR words are in
``dialogues/spear.toml``; ``coachbot.dialogue.templates.spear_templates()`` loads them): explain
reads no files. Phrase and joiner keys always use their first variant (a predicate's phrase is part
of the domain and must not change from run to run); only the sentences in
:func:`coachbot.explain.describe.update_text` pick variants with an rng.

Example:
    >>> book = {"spear_join_in": "{a} in {b}"}
    >>> phrase("spear_join_in", Words(book), a="the stove", b="the kitchen")
    'the stove in the kitchen'
    >>> join_list(["the kitchen", "the hallway", "the porch"], "or")
    'the kitchen, the hallway or the porch'
    >>> dedupe_words("Keep out of the the kitchen")
    'Keep out of the kitchen'
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol

if TYPE_CHECKING:  # pragma: no cover
    from coachbot.explain.predicates import Predicate

#: Predicate kinds that name a place, so an intersection reads "the north half of <place>".
PLACE_KINDS = frozenset({"room", "hallway", "area", "sphere", "zone"})
SIDE_KINDS = frozenset({"half", "quadrant"})
NEAR_KINDS = frozenset({"near_exit"})
_VERTICAL = ("north", "south")
_GROUP_WORDS = ("and", "or")
_HORIZONTAL = ("east", "west")


class Phrasebook(Protocol):
    """Where explain's words come from: a fixed phrase for a template key.

    ``coachbot.dialogue.templates.Templates`` is one (with ``dialogues/spear.toml`` loaded for the
    ``spear_*`` keys); :class:`Words` is one over a plain mapping.
    """

    def fixed(self, key: str, **fields: Any) -> str:
        """The first variant of ``key`` filled with ``fields``; ``KeyError`` for an unknown key."""
        ...


@dataclass(frozen=True)
class Words:
    """A :class:`Phrasebook` over a mapping of key to one ``str.format`` pattern (examples, tests)."""

    patterns: Mapping[str, str]

    def fixed(self, key: str, **fields: Any) -> str:
        return self.patterns[key].format(**fields)


def phrase(key: str, templates: Phrasebook, **fields: Any) -> str:
    """Fill the first variant of ``key`` (deterministic, no rng, no variant memory).

    Raises:
        KeyError: ``key`` is not in ``templates``.
    """
    return templates.fixed(key, **fields)


_DOUBLED = re.compile(r"\b(\w+)(\s+\1\b)+", re.IGNORECASE)


def dedupe_words(text: str) -> str:
    """Collapse a word repeated back to back ("the the" -> "the"), keeping the first's case."""
    return _DOUBLED.sub(lambda m: m.group(1), text)


def join_list(items: Sequence[str], connector: str) -> str:
    """Join phrases as English lists: ``A``, ``A or B``, ``A, B or C``.

    If any item is itself a group joined with "and" or "or" ("the kitchen and the north half of
    the building"), the last item is set off with a comma too, so the grouping stays readable:
    "the kitchen and the porch, or the hallway".
    """
    items = [i for i in items if i]
    if not items:
        return ""
    if len(items) == 1:
        return items[0]
    word = f" {connector} "
    grouped = any(f" {w} " in i for i in items for w in _GROUP_WORDS)
    head = ", ".join(items[:-1])
    return f"{head}{',' if grouped else ''}{word}{items[-1]}"


def _sides(pred: "Predicate") -> tuple[str | None, str | None] | None:
    """The (vertical, horizontal) compass words of a half/quadrant predicate, from its id."""
    _, _, arg = pred.id.partition(":")
    words = arg.split("-")
    v = next((w for w in words if w in _VERTICAL), None)
    h = next((w for w in words if w in _HORIZONTAL), None)
    if (v is None and h is None) or len(words) != (v is not None) + (h is not None):
        return None
    return v, h


def compose_phrase(parts: Sequence["Predicate"], templates: Phrasebook) -> str:
    """A readable phrase for the intersection of ``parts``.

    Places (rooms, hallways, areas, zones) are the head noun; halves and quadrants restrict it
    ("the north half of the kitchen"); exits narrow it further ("the part of the kitchen near the
    back door"). Predicates of other kinds are joined with "and".

    Example:
        >>> from coachbot.explain.predicates import Predicate
        >>> compose_phrase([Predicate("room:kitchen", "the kitchen", kind="room"),
        ...                 Predicate("half:north", "the north half of the building", kind="half")],
        ...                Words({"spear_half": "the {side} half of {place}"}))
        'the north half of the kitchen'
    """
    places, others, nears = [], [], []
    vertical = horizontal = None
    for p in parts:
        side = _sides(p) if p.kind in SIDE_KINDS else None
        if side is not None:
            vertical = vertical or side[0]
            horizontal = horizontal or side[1]
        elif p.kind in NEAR_KINDS:
            nears.append(p.locative or p.phrase)
        elif p.kind in PLACE_KINDS or p.kind in SIDE_KINDS:
            places.append(p.phrase)
        else:
            others.append(p.phrase)
    head = places[0] if places else None
    for place in places[1:]:
        head = phrase("spear_join_in", templates, a=head, b=place)
    if vertical or horizontal:
        place = head or phrase("spear_building", templates)
        if vertical and horizontal:
            head = phrase("spear_quarter", templates, side=f"{vertical}-{horizontal}", place=place)
        else:
            head = phrase("spear_half", templates, side=vertical or horizontal, place=place)
    if nears:
        near = join_list(nears, phrase("spear_and", templates))
        head = phrase("spear_join_near", templates, place=head or phrase("spear_building", templates), near=near)
    for other in others:
        head = other if head is None else phrase("spear_join_and", templates, a=head, b=other)
    return dedupe_words(head or "")
