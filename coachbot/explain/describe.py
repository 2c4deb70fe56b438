"""SPEAR's reward updates in words: the three styles of thesis 3.2.6.2 and their text.

- **C1, no set cover**: the states themselves, in machine terms ("(3, 4-7), (4, 5)").
- **C2, exact cover**: a cover that claims nothing outside S-bar (plus any don't-care states),
  found by SPEAR-IP over only the predicates that lie inside that allowed set.
- **C3, relaxed cover**: SPEAR-IP's own cover, which may overstate (claim states outside S-bar)
  for shorter words; when S-bar cannot be covered at all it covers what it can and understates.

Each :class:`Update` carries Hayes & Shah's scores: overstatement (claimed states not in S-bar)
and understatement (S-bar states not claimed). All wording comes from the phrasebook the caller
passes (``dialogues/spear.toml``'s keys); the sentences are rendered by a :class:`Speaker`.

Example:
    >>> import numpy as np
    >>> from coachbot.explain.phrasing import Words
    >>> from coachbot.explain.predicates import Predicate, evaluate_predicates
    >>> ps = evaluate_predicates([
    ...     (Predicate("room:kitchen", "the kitchen", kind="room"), np.array([1, 1, 0, 0, 0], bool)),
    ...     (Predicate("hallway:north", "the north hallway", kind="hallway"), np.array([0, 0, 1, 1, 0], bool))])
    >>> render_dnf(ps, [0, 1], templates=Words({"spear_or": "or"}))
    'the kitchen or the north hallway'
    >>> score_update([0, 1, 2, 3], [0, 1, 2])
    (1, 0)
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any, ClassVar, Protocol, TypeVar

import numpy as np

from coachbot.explain.phrasing import Phrasebook, dedupe_words, join_list, phrase
from coachbot.explain.spear_ip import CoverResult, solve_spear_ip

if TYPE_CHECKING:  # pragma: no cover
    from coachbot.explain.predicates import PredicateSet

STYLES = ("C1", "C2", "C3")


class Said(Protocol):
    """A rendered sentence: a (frozen) dataclass with its text and the variant it came from
    (``coachbot.dialogue.templates.Utterance`` is one)."""

    __dataclass_fields__: ClassVar[dict[str, Any]]

    @property
    def text(self) -> str: ...

    @property
    def template(self) -> str: ...


_SaidT = TypeVar("_SaidT", bound=Said)
_SaidT_co = TypeVar("_SaidT_co", bound=Said, covariant=True)


class Speaker(Phrasebook, Protocol[_SaidT_co]):
    """A :class:`Phrasebook` that also says whole sentences, a variant picked with an rng
    (``coachbot.dialogue.templates.Templates`` is one)."""

    def render(self, key: str, rng: np.random.Generator, **fields: Any) -> _SaidT_co:
        """Fill a variant of ``key`` chosen with ``rng``."""
        ...


@dataclass(frozen=True)
class Update:
    """One reward update, ready to be said.

    Attributes:
        style: ``"C1"`` no cover (raw states), ``"C2"`` exact cover, ``"C3"`` relaxed cover.
        predicates: Predicate columns of the cover (empty for C1).
        states: The states the update claims, sorted.
        overstatement: Claimed states not in S-bar.
        understatement: States of S-bar not claimed.
        dnf: The readable DNF ("the kitchen or the north half of the hallway"); for C1 the cells.
        terms: The DNF's disjuncts, one phrase each (natural text lists them with "and").
        no_cover: True when C1 was used because no predicates could cover S-bar (case 2).
        cover: The SPEAR-IP result behind a C2/C3 update.
    """

    style: str
    predicates: tuple[int, ...]
    states: tuple[int, ...]
    overstatement: int
    understatement: int
    dnf: str
    terms: tuple[str, ...] = ()
    no_cover: bool = False
    cover: CoverResult | None = None


def score_update(claimed_states: Iterable[int], target_states: Iterable[int]) -> tuple[int, int]:
    """Hayes & Shah's scores: (claimed but not targeted, targeted but not claimed)."""
    claimed, target = set(map(int, claimed_states)), set(map(int, target_states))
    return len(claimed - target), len(target - claimed)


def term_phrases(pset: "PredicateSet", selected: Iterable, templates: Phrasebook) -> list[str]:
    """The phrase of each DNF term.

    A term is a predicate column ``j`` (its phrase, composites included) or a tuple of literals,
    a conjunction as Quine-McCluskey returns it: ``j >= 0`` is predicate j, ``~j`` (= -j-1) is
    "not predicate j". A tuple reads "X and Y", negations "X but not Y or Z", no positives
    "everywhere except Y", and the empty tuple "everywhere".
    """
    out = []
    for term in selected:
        if isinstance(term, (int, np.integer)):
            out.append(pset.predicates[int(term)].phrase)
            continue
        pos = [pset.predicates[j].phrase for j in term if j >= 0]
        neg = [pset.predicates[~j].phrase for j in term if j < 0]
        text = join_list(pos, phrase("spear_and", templates)) if pos else ""
        if neg:
            negated = join_list(neg, phrase("spear_or", templates))
            text = (phrase("spear_but_not", templates, term=text, negated=negated) if pos
                    else phrase("spear_everywhere_but", templates, negated=negated))
        out.append(dedupe_words(text or phrase("spear_everywhere", templates)))
    return out


def render_dnf(pset: "PredicateSet", selected: Iterable, *, connector: str | None = None,
               templates: Phrasebook) -> str:
    """Render a cover (or QM's terms) as readable English: "A", "A or B", "A, B or C".

    ``connector`` defaults to "or" (``spear_or`` of ``templates``); the natural negative text lists
    with "and" instead ("keep out of A and B"). Doubled words ("the the") never survive.
    """
    word = connector if connector is not None else phrase("spear_or", templates)
    return dedupe_words(join_list(term_phrases(pset, selected, templates), word))


def describe_cells(states: Sequence[int], coords: np.ndarray | None = None, *, max_runs: int | None = None,
                   templates: Phrasebook) -> str:
    """C1's raw description: runs of cells along each row, "(3, 4-7), (4, 5)".

    With 2-D ``coords`` (a grid's ``cells``, [row, col]) consecutive columns in a row merge into
    one run; other coordinates are listed point by point; without coords the state numbers are
    listed. ``max_runs`` cuts the list short with "and N more".
    """
    states = sorted(set(map(int, states)))
    items: list[str] = []
    if coords is not None and np.asarray(coords).shape[1:] == (2,):
        rc = sorted((int(coords[s][0]), int(coords[s][1])) for s in states)
        i = 0
        while i < len(rc):
            r, c0 = rc[i]
            j = i
            while j + 1 < len(rc) and rc[j + 1] == (r, rc[j][1] + 1):
                j += 1
            c1 = rc[j][1]
            items.append(phrase("spear_raw_cell", templates, row=r, col=c0) if c0 == c1
                         else phrase("spear_raw_run", templates, row=r, col0=c0, col1=c1))
            i = j + 1
    elif coords is not None:
        items = ["(" + ", ".join(f"{float(v):g}" for v in np.asarray(coords)[s]) + ")" for s in states]
    else:
        items = [str(s) for s in states]
    more = 0
    if max_runs is not None and len(items) > max_runs:
        more, items = len(items) - max_runs, items[:max_runs]
    text = ", ".join(items)
    return phrase("spear_raw_more", templates, cells=text, n=more) if more else text


def raw_update(targets: Iterable[int], coords: np.ndarray | None = None, *, no_cover: bool = False,
               max_runs: int | None = None, templates: Phrasebook) -> Update:
    """C1: the target states themselves; claims exactly S-bar (both scores 0)."""
    states = tuple(sorted(set(map(int, targets))))
    return Update("C1", (), states, 0, 0, describe_cells(states, coords, max_runs=max_runs, templates=templates),
                  no_cover=no_cover)


def _cover_update(style: str, pset: "PredicateSet", columns: Sequence[int], targets, cover: CoverResult,
                  templates: Phrasebook) -> Update:
    columns = tuple(int(j) for j in columns)
    claimed = pset.union(columns)
    over, under = score_update(claimed, targets)
    terms = tuple(term_phrases(pset, columns, templates))
    return Update(style, columns, tuple(int(s) for s in claimed), over, under,
                  dedupe_words(join_list(list(terms), phrase("spear_or", templates))), terms, False, cover)


def exact_update(pset: "PredicateSet", targets: Iterable[int], *, dont_care: Iterable[int] = (),
                 avoid: Iterable[int] = (), L: float = 1e4, time_limit: float = 10.0, solver: str = "auto",
                 coords: np.ndarray | None = None, templates: Phrasebook) -> Update:
    """C2: the cheapest cover using only predicates that lie inside S-bar plus ``dont_care``.

    Overstatement is then at most the don't-care states claimed (0 without don't-cares). If no such
    cover exists the update falls back to C1 with ``no_cover=True``.
    """
    targets = sorted(set(map(int, targets)))
    allowed = sorted(set(targets) | set(map(int, dont_care)))
    cols = pset.within(allowed)
    sub = pset.subset(cols)
    cover = solve_spear_ip(sub, targets, list(avoid), sub.costs, L=L, time_limit=time_limit, solver=solver)
    if cover.case == 2:
        return raw_update(targets, coords, no_cover=True, templates=templates)
    return _cover_update("C2", pset, [int(cols[j]) for j in cover.selected], targets, cover, templates)


def relaxed_update(pset: "PredicateSet", targets: Iterable[int], avoid: Iterable[int] = (), *,
                   cover: CoverResult | None = None, L: float = 1e4, time_limit: float = 10.0,
                   solver: str = "auto", coords: np.ndarray | None = None,
                   templates: Phrasebook) -> Update:
    """C3: SPEAR-IP's cover over all predicates (pass ``cover`` to reuse one already solved).

    When some targets are covered by no predicate, the rest are covered and the missing ones
    are the understatement; with nothing coverable the update is C1 with ``no_cover=True``.
    """
    targets = sorted(set(map(int, targets)))
    avoid = list(avoid)
    if cover is None:
        cover = solve_spear_ip(pset, targets, avoid, pset.costs, L=L, time_limit=time_limit, solver=solver)
    if cover.case == 2:
        coverable = sorted(set(targets) - set(cover.uncovered))
        if not coverable:
            return raw_update(targets, coords, no_cover=True, templates=templates)
        cover = solve_spear_ip(pset, coverable, avoid, pset.costs, L=L, time_limit=time_limit, solver=solver)
    return _cover_update("C3", pset, cover.selected, targets, cover, templates)


def update_text(update: Update, templates: Speaker[_SaidT], rng: np.random.Generator, *, baseline: bool = False,
                negative: bool = True, key: str | None = None, **fields: Any) -> _SaidT:
    """The sentence for ``update``.

    ``baseline`` gives the thesis's wording ("There's a bad reward in {dnf}."); otherwise the
    natural one ("Keep out of the north hallway and the kitchen: there's fire there."), which
    lists a negative update's places with "and". ``negative=False`` is for good rewards
    ("Head for ..."). ``key`` picks another template with a ``{dnf}`` (or, for C1, ``{cells}``)
    slot; ``fields`` fill its other slots. ``templates`` must include ``dialogues/spear.toml``
    (``load_templates(..., "spear")``). The sentence comes back as ``templates`` renders it, with
    doubled words collapsed.

    Raises:
        ValueError: The update claims no states (with an empty S-bar the coach stays quiet).
    """
    if not update.states:
        raise ValueError("an empty update has nothing to say: with an empty S-bar the coach stays quiet")
    sign = "" if negative else "_positive"
    if update.style == "C1":
        if key is None:
            if baseline:
                key = f"spear_baseline_raw{sign}"
            elif update.no_cover:
                key = "spear_no_cover_cells" if negative else "spear_no_cover_positive"
            else:
                key = "spear_raw_negative" if negative else "spear_raw_positive"
        said = templates.render(key, rng, cells=update.dnf, **fields)
    else:
        if key is None:
            key = f"spear_baseline{sign}" if baseline else ("spear_negative" if negative else "spear_positive")
        dnf = update.dnf
        if not baseline and negative and update.terms:
            dnf = join_list(list(update.terms), phrase("spear_and", templates))
        said = templates.render(key, rng, dnf=dnf, **fields)
    return replace(said, text=dedupe_words(said.text))
