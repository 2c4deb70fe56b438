"""Communicable predicates (thesis 3.2.4.3): boolean state classifiers with a phrase and a cost.

Every predicate is evaluated once per domain into one sparse boolean state-by-predicate matrix
(:class:`PredicateSet`); SPEAR-IP's U and V (Eq. 3.3-3.4) are just row slices of it. Composite
predicates are intersections of base predicates from the power set up to a size bound
(:func:`with_composites`). The building-grounded predicates are in :mod:`.building`, the random
n-sphere ones (thesis 3.2.5.2) in :func:`sphere_predicates`.

Example:
    >>> import numpy as np
    >>> ps = evaluate_predicates([
    ...     (Predicate("room:a", "room a", kind="room"), np.array([1, 1, 0, 0], bool)),
    ...     (Predicate("room:b", "room b", kind="room"), np.array([0, 1, 1, 0], bool))])
    >>> len(ps), ps.states_of(1).tolist(), ps.union([0, 1]).tolist()
    (2, [1, 2], [0, 1, 2])
    >>> from coachbot.explain.phrasing import Words
    >>> joiners = Words({"spear_join_in": "the part of {a} in {b}"})
    >>> [p.phrase for p in with_composites(ps, templates=joiners).predicates]
    ['room a', 'room b', 'the part of room a in room b']
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
import numpy as np
import scipy.sparse as sp

from coachbot.explain.phrasing import Phrasebook, compose_phrase, phrase


@dataclass(frozen=True)
class Predicate:
    """One communicable predicate.

    Attributes:
        id: Unique id, ``"kind:name"`` for base predicates (``"room:kitchen"``, ``"half:north"``,
            ``"near_exit:back"``, ``"sphere:17"``), ``"and(a,b)"`` for composites.
        phrase: How the coach says it ("the kitchen", "the area near the back door").
        cost: c_j of Eq. 3.1, > 0; defaults to the phrase length (the thesis's suggestion).
        parts: For a composite, the ids of the base predicates it intersects; ``()`` otherwise.
        kind: ``room``, ``hallway``, ``area``, ``half``, ``quadrant``, ``near_exit``, ``sphere``,
            ``composite`` or any other word for other domains.
        locative: How it reads after a place, for predicates whose phrase is not a place of its own
            ("near the back door" for "the area near the back door"); ``""`` when not needed.
    """

    id: str
    phrase: str
    cost: float | None = None
    parts: tuple[str, ...] = ()
    kind: str = "base"
    locative: str = ""

    def __post_init__(self) -> None:
        cost = float(len(self.phrase)) if self.cost is None else float(self.cost)
        if not math.isfinite(cost) or cost <= 0:
            raise ValueError(f"predicate {self.id!r}: cost must be a finite number > 0, got {self.cost!r}")
        object.__setattr__(self, "cost", cost)


@dataclass(frozen=True, eq=False)
class PredicateSet:
    """Predicates and their sparse boolean state-by-predicate matrix.

    Attributes:
        predicates: The predicates, one per column.
        matrix: ``scipy.sparse.csc_matrix`` of bool, shape ``[n_states, n_predicates]``; column j
            holds the states where predicate j is true.
    """

    predicates: tuple[Predicate, ...]
    matrix: sp.csc_matrix
    _costs: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        m = sp.csc_matrix(self.matrix, dtype=bool)
        m.sum_duplicates()
        m.sort_indices()
        m.eliminate_zeros()
        if m.shape[1] != len(self.predicates):
            raise ValueError(f"matrix has {m.shape[1]} columns for {len(self.predicates)} predicates")
        object.__setattr__(self, "predicates", tuple(self.predicates))
        object.__setattr__(self, "matrix", m)
        object.__setattr__(self, "_costs", np.array([p.cost for p in self.predicates], dtype=float))

    def __len__(self) -> int:
        return len(self.predicates)

    def by_state(self) -> sp.csr_matrix:
        """The same matrix in CSR form (rows = states), built once: U and V are row slices of it."""
        csr = self.__dict__.get("_csr")
        if csr is None:
            csr = self.matrix.tocsr()
            object.__setattr__(self, "_csr", csr)
        return csr

    @property
    def n_states(self) -> int:
        return int(self.matrix.shape[0])

    @property
    def costs(self) -> np.ndarray:
        """c_j per predicate, float ``[n_predicates]`` (read-only copy)."""
        return self._costs.copy()

    @property
    def ids(self) -> list[str]:
        return [p.id for p in self.predicates]

    def index(self, predicate_id: str) -> int:
        """The column of the predicate with id ``predicate_id``.

        Raises:
            KeyError: No such predicate.
        """
        for j, p in enumerate(self.predicates):
            if p.id == predicate_id:
                return j
        raise KeyError(f"no predicate {predicate_id!r}")

    def states_of(self, j: int) -> np.ndarray:
        """The sorted state indices where predicate ``j`` is true."""
        m = self.matrix
        return m.indices[m.indptr[j]:m.indptr[j + 1]].astype(np.int64)

    def union(self, js: Iterable[int]) -> np.ndarray:
        """The sorted states where any of the predicates ``js`` is true."""
        js = list(js)
        if not js:
            return np.zeros(0, dtype=np.int64)
        return np.unique(np.concatenate([self.states_of(int(j)) for j in js]))

    def subset(self, js: Iterable[int]) -> "PredicateSet":
        """A new set with only the columns ``js``, in that order."""
        js = [int(j) for j in js]
        return PredicateSet(tuple(self.predicates[j] for j in js), self.matrix[:, js])

    def within(self, allowed: Iterable[int]) -> np.ndarray:
        """The columns whose states all lie in ``allowed`` (the only ones an exact cover may use)."""
        mask = np.zeros(self.n_states, dtype=bool)
        mask[np.asarray(list(allowed), dtype=np.int64)] = True
        m = self.matrix
        column = np.repeat(np.arange(len(self)), np.diff(m.indptr))  # the column of each nonzero
        outside = np.bincount(column, weights=~mask[m.indices], minlength=len(self))
        return np.flatnonzero(outside == 0)


def evaluate_predicates(classifiers: Sequence[tuple[Predicate, np.ndarray]], *, n_states: int | None = None) -> PredicateSet:
    """Stack each classifier's boolean vector over states (evaluated once) into a :class:`PredicateSet`.

    Raises:
        ValueError: Vectors of different lengths, duplicate ids, or no classifiers and no ``n_states``.
    """
    if not classifiers and n_states is None:
        raise ValueError("no classifiers: give n_states for an empty predicate set")
    preds, cols = [], []
    for pred, vector in classifiers:
        v = np.asarray(vector, dtype=bool).ravel()
        if n_states is None:
            n_states = len(v)
        if len(v) != n_states:
            raise ValueError(f"predicate {pred.id!r} has {len(v)} states, expected {n_states}")
        preds.append(pred)
        cols.append(np.flatnonzero(v))
    assert n_states is not None  # set by the first classifier, or given
    return from_columns(preds, cols, int(n_states))


def from_columns(predicates: Sequence[Predicate], columns: Sequence[np.ndarray], n_states: int) -> PredicateSet:
    """Build a :class:`PredicateSet` from each predicate's state indices."""
    ids = [p.id for p in predicates]
    if len(set(ids)) != len(ids):
        dup = next(i for i in ids if ids.count(i) > 1)
        raise ValueError(f"duplicate predicate id {dup!r}")
    lengths = np.array([len(c) for c in columns], dtype=np.int64)
    indptr = np.concatenate([[0], np.cumsum(lengths)])
    indices = np.concatenate([np.asarray(c, dtype=np.int64) for c in columns]) if columns else np.zeros(0, np.int64)
    data = np.ones(len(indices), dtype=bool)
    return PredicateSet(tuple(predicates), sp.csc_matrix((data, indices, indptr), shape=(n_states, len(predicates))))


def combine(*sets: PredicateSet) -> PredicateSet:
    """Concatenate predicate sets over the same states (ids must stay unique)."""
    if not sets:
        raise ValueError("combine() needs at least one predicate set")
    n = {s.n_states for s in sets}
    if len(n) != 1:
        raise ValueError(f"predicate sets over different numbers of states: {sorted(n)}")
    preds = tuple(p for s in sets for p in s.predicates)
    ids = [p.id for p in preds]
    if len(set(ids)) != len(ids):
        raise ValueError(f"duplicate predicate id {next(i for i in ids if ids.count(i) > 1)!r}")
    return PredicateSet(preds, sp.hstack([s.matrix for s in sets], format="csc"))


def with_composites(base: PredicateSet, max_size: int = 2, *, max_predicates: int | None = None,
                    templates: Phrasebook) -> PredicateSet:
    """Add every non-empty intersection of 2..``max_size`` base predicates (the bounded power set).

    The base predicates keep their columns. A composite whose state set equals a base predicate's,
    or an earlier composite's, is dropped unless it is cheaper than the earlier composite (the
    cheapest phrasing of each state set is kept). Its cost is the sum of its parts' costs and its
    phrase is composed with the joiners of ``templates`` (``dialogues/spear.toml``'s: "the north half
    of the kitchen").

    Args:
        base: The base predicates.
        max_size: Largest number of base predicates in one intersection (>= 1).
        max_predicates: Cap on the total; the cheapest composites are kept.
        templates: The joiners (``spear_join_*``, ``spear_half``... of ``dialogues/spear.toml``).

    Raises:
        ValueError: ``max_size < 1`` or ``max_predicates < len(base)``.
    """
    if max_size < 1:
        raise ValueError(f"max_size must be >= 1, got {max_size!r}")
    if max_predicates is not None and max_predicates < len(base):
        raise ValueError(f"max_predicates={max_predicates} is fewer than the {len(base)} base predicates")
    n = len(base)
    sets = [base.states_of(j) for j in range(n)]
    seen: dict[bytes, int] = {}
    for j, s in enumerate(sets):
        seen.setdefault(s.tobytes(), -1 - j)  # negative: a base predicate, never replaced
    # Pairs that meet at all, from one sparse product, so empty intersections are never formed.
    gram = (base.matrix.T.astype(np.int32) @ base.matrix.astype(np.int32)).tocsr()
    gram.sort_indices()
    meets = [gram.indices[gram.indptr[j]:gram.indptr[j + 1]] for j in range(n)]
    costs = base.costs
    kept: list[tuple[tuple[int, ...], np.ndarray, float]] = []
    frontier: list[tuple[tuple[int, ...], np.ndarray]] = [((j,), sets[j]) for j in range(n) if len(sets[j])]
    for _size in range(2, max_size + 1):
        grown: list[tuple[tuple[int, ...], np.ndarray]] = []
        for combo, states in frontier:
            candidates = meets[combo[0]]
            for j in combo[1:]:
                candidates = np.intersect1d(candidates, meets[j], assume_unique=True)
            for b in candidates[candidates > combo[-1]].tolist():
                inter = np.intersect1d(states, sets[b], assume_unique=True)
                if not len(inter):
                    continue
                new = combo + (b,)
                grown.append((new, inter))
                cost = float(costs[list(new)].sum())
                key = inter.tobytes()
                if key not in seen:
                    seen[key] = len(kept)
                    kept.append((new, inter, cost))
                elif seen[key] >= 0 and cost < kept[seen[key]][2]:
                    kept[seen[key]] = (new, inter, cost)
        frontier = grown
    if max_predicates is not None and n + len(kept) > max_predicates:
        order = sorted(range(len(kept)), key=lambda i: (kept[i][2], i))[: max_predicates - n]
        kept = [kept[i] for i in sorted(order)]
    preds = list(base.predicates)
    cols = list(sets)
    for combo, states, cost in kept:
        parts = [base.predicates[j] for j in combo]
        flat = tuple(dict.fromkeys(pid for p in parts for pid in (p.parts or (p.id,))))
        preds.append(Predicate(f"and({','.join(p.id for p in parts)})", compose_phrase(parts, templates),
                               cost, flat, "composite"))
        cols.append(states)
    return from_columns(preds, cols, base.n_states)


def sphere_predicates(coords: np.ndarray, n: int, rng: np.random.Generator, *,
                      radius_range: tuple[float, float] = (1.0, 5.0), first_number: int = 1,
                      templates: Phrasebook) -> PredicateSet:
    """Random n-sphere predicates over state coordinates (thesis 3.2.5.2): "non-tailored language".

    Each sphere is centred on a state drawn uniformly and has a radius drawn uniformly from
    ``radius_range`` (coordinate units), so none is empty. Predicate ``k`` (from ``first_number``)
    has id ``"sphere:k"`` and phrase ``"zone k"``.

    Args:
        coords: float ``[S, d]`` state coordinates (for a grid, ``grid.cells``).
        n: Number of spheres.
        rng: The only source of randomness (same seed, same spheres).
        radius_range: (low, high) radius, low > 0.
        templates: The phrase of a zone (``spear_zone``).

    Example:
        >>> import numpy as np
        >>> from coachbot.explain.phrasing import Words
        >>> ps = sphere_predicates(np.argwhere(np.ones((5, 5))), 3, np.random.default_rng(0),
        ...                        templates=Words({"spear_zone": "zone {number}"}))
        >>> len(ps), ps.predicates[0].phrase
        (3, 'zone 1')
    """
    from scipy.spatial import cKDTree

    coords = np.asarray(coords, dtype=float)
    if coords.ndim != 2 or not len(coords):
        raise ValueError(f"coords must be a non-empty [S, d] array, got shape {coords.shape}")
    lo, hi = map(float, radius_range)
    if not 0 < lo <= hi:
        raise ValueError(f"radius_range must be 0 < low <= high, got {radius_range!r}")
    centres = coords[rng.integers(0, len(coords), size=int(n))]
    radii = rng.uniform(lo, hi, size=int(n))
    hits = cKDTree(coords).query_ball_point(centres, radii, return_sorted=True) if n else []
    preds = [Predicate(f"sphere:{k}", phrase("spear_zone", templates, number=k), kind="sphere")
             for k in range(first_number, first_number + int(n))]
    return from_columns(preds, [np.asarray(h, dtype=np.int64) for h in hits], len(coords))


def building_predicates(building, grid, *, near_radius: int | None = None,
                        templates: Phrasebook) -> PredicateSet:
    """The building-grounded predicates of a building, over the states of ``grid``.

    In order: the building's regions (rooms, hallways, areas, with the phrases of the domain
    file; ids ``"room:kitchen"``, ``"hallway:hallway"``, ``"area:entryway"``), the north, south,
    east and west halves of the building (``"half:north"``: rows ``r`` with ``2r < height``), its
    four quadrants (``"quadrant:north-west"``) and, for each exit, the cells within
    ``near_radius`` steps of it through passable cells (``"near_exit:back"``, "the area near the back
    door"). Empty predicates are left out. Costs are phrase lengths.

    Args:
        building: A :class:`coachbot.sim.evacuation.building.Building`.
        grid: Its :class:`coachbot.planning.GridMDP` (states = passable cells).
        near_radius: Steps that count as "near" an exit; default ``max(3, min(height, width) // 8)``.
        templates: The phrases (``dialogues/spear.toml``'s keys).

    Example:
        >>> from coachbot.sim.evacuation.building import load_building, default_building_path
        >>> from coachbot.sim.evacuation.world import EvacuationWorld
        >>> from coachbot.dialogue.templates import spear_templates
        >>> b = load_building(default_building_path()); g = EvacuationWorld(b).grid
        >>> ps = building_predicates(b, g, templates=spear_templates())
        >>> ps.predicates[ps.index("room:kitchen")].phrase, len(ps.states_of(ps.index("room:kitchen")))
        ('the kitchen', 12)
    """
    from scipy.sparse.csgraph import dijkstra

    h, w = building.height, building.width
    index = np.asarray(grid.index)
    cells = np.asarray(grid.cells)
    preds: list[Predicate] = []
    cols: list[np.ndarray] = []

    def add(pred: Predicate, states: np.ndarray) -> None:
        states = np.unique(np.asarray(states, dtype=np.int64))
        states = states[states >= 0]
        if len(states):
            preds.append(pred)
            cols.append(states)

    for region in building.regions:
        rc = np.array(region.cells, dtype=np.int64).reshape(-1, 2)
        add(Predicate(f"{region.kind}:{region.id}", region.phrase, kind=region.kind), index[rc[:, 0], rc[:, 1]])
    place = phrase("spear_building", templates)
    north, west = cells[:, 0] * 2 < h, cells[:, 1] * 2 < w
    sides = {"north": north, "south": ~north, "east": ~west, "west": west}
    for side, mask in sides.items():
        add(Predicate(f"half:{side}", phrase("spear_half", templates, side=side, place=place), kind="half"),
            np.flatnonzero(mask))
    for v, hz in itertools.product(("north", "south"), ("east", "west")):
        side = f"{v}-{hz}"
        add(Predicate(f"quadrant:{side}", phrase("spear_quarter", templates, side=side, place=place), kind="quadrant"),
            np.flatnonzero(sides[v] & sides[hz]))
    if building.exits:
        radius = max(3, min(h, w) // 8) if near_radius is None else int(near_radius)
        if radius < 0:
            raise ValueError(f"near_radius must be >= 0, got {near_radius!r}")
        sources = [int(index[e.cell]) for e in building.exits]
        dist = dijkstra(_adjacency(index), unweighted=True, indices=sources, limit=radius + 0.5)
        for e, row in zip(building.exits, np.atleast_2d(dist)):
            add(Predicate(f"near_exit:{e.id}", phrase("spear_near", templates, exit=e.phrase), kind="near_exit",
                          locative=phrase("spear_near_locative", templates, exit=e.phrase)),
                np.flatnonzero(row <= radius))
    return from_columns(preds, cols, len(cells))


def exit_predicates(building, grid) -> PredicateSet:
    """One predicate per exit of ``building``, true at the exit's cell only ("exit:back", "the back door").

    The words of a positive evacuation update (the way out the evacuee never found); kept apart from
    :func:`building_predicates`, whose covers describe where the fire is.
    """
    index = np.asarray(grid.index)
    preds = [Predicate(f"exit:{e.id}", e.phrase, kind="exit") for e in building.exits]
    cols = [np.array([index[e.cell]], dtype=np.int64) for e in building.exits]
    return from_columns(preds, cols, len(grid.cells))


def _adjacency(index: np.ndarray) -> sp.csr_matrix:
    """The 4-connected adjacency of passable cells (``index >= 0``) as a sparse matrix over states."""
    n = int(index.max()) + 1 if index.size else 0
    rows, cols = [], []
    for a, b in ((index[:-1, :], index[1:, :]), (index[:, :-1], index[:, 1:])):  # vertical, horizontal pairs
        both = (a >= 0) & (b >= 0)
        rows += [a[both], b[both]]
        cols += [b[both], a[both]]
    r, c = np.concatenate(rows), np.concatenate(cols)
    return sp.csr_matrix((np.ones(len(r)), (r, c)), shape=(n, n))
