"""Roll an alternative out against the MARS recommendation on the shared PMF ("why not ...?", "what if ...?").

A :class:`Plan` is a path of states from the human's square, ending (usually) with the goal
action (defuse, dig) on its last square. Every plan is scored on the PMF as it is now, the
drones' next readings unknown:

* ``p_goal``: the chance of a target on the goal square, which is also the expected number of
  targets the plan finds (one goal action);
* ``moves``: the squares walked;
* ``p_hazard`` (Minesweeper, where leaving a mined square sets it off): the chance of setting off
  at least one mine on the way, ``1 - prod(1 - pmf(s))`` over the distinct squares left, and
  ``expected_lost``, the expected number set off (``sum pmf(s)``);
* ``value``: the plan's discounted return in the human MDP of Eq. 5.2-5.5, the quantity MARS
  maximises, so no plan beats the recommendation on it (up to value iteration's tolerance).

The alternatives:

* :func:`to_square`: walk to a square and take the goal action there, by the careful route (the
  fewest moves, a square with mine probability ``p`` counting as ``1 + DETOUR * p`` moves to leave
  in Minesweeper; plain shortest paths in the treasure hunt);
* :func:`step_then`: one move in a direction, then the recommendation's policy from there (or,
  without a stored policy, the careful route to the recommended square);
* :func:`best_in`: the square of an area whose :func:`to_square` plan has the highest value;
* :func:`likeliest`: the square most likely to hold a target (ties: the nearest), of the whole map
  or of a set of squares, and :func:`to_likeliest`, the careful route there: what the heatmap
  shows, and what the heatmap condition's answers compare against (no recommendation is shown there);
* :func:`same_chance`: the one definition of a tie between two chances (relative tolerance
  :data:`TIE_RTOL`), used by :func:`likeliest` and :func:`tied_with` (how many reachable open
  squares, of the map or of a set, share a square's chance) and by the answers that compare chances;
* :func:`step_to`: one move in a direction, then the careful route to a given square;
* :func:`map_step`: the next action of a player who reads only the heatmap (the heatmap
  condition's autoplay step): defuse a likely square before leaving it, else head for the hottest.

Named areas (:data:`AREAS`, :func:`area_states`): the map's halves, quarters and centre; the
phrases people use for them are in :data:`coachbot.dialogue.vocabulary.SEARCH_AREAS`.

Pure computation: the session phrases the numbers.

Example:
    >>> import numpy as np
    >>> from coachbot.search.grid import SearchMap
    >>> from coachbot.search.world import SearchWorld, Sensor
    >>> m = SearchMap(np.ones((1, 3), bool))
    >>> w = SearchWorld(m, np.array([0, 0, 1], bool), np.array([0.5, 0.0, 0.8]), 0, [0], Sensor(0.1, 0.1), 1,
    ...                 detonate_on_leave=True)
    >>> p = to_square(w, human_model(w, HumanParams()), 2)
    >>> p.path, p.moves, round(p.p_goal, 2), round(p.p_hazard, 2)
    ((0, 1, 2), 2, 0.8, 0.5)
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import pairwise

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import dijkstra

from coachbot.planning.mdp import TabularMDP
from coachbot.search.grid import MOVE_NAMES, SearchMap
from coachbot.search.mars import GOAL, Recommendation, rollout_to_goal
from coachbot.search.rewards import HumanParams, human_mdp
from coachbot.search.world import SearchWorld

#: The named areas of a map: halves (a middle row or column counts as north / west), quarters, the centre third.
AREAS = ("north_half", "south_half", "east_half", "west_half", "north_east", "north_west", "south_east",
         "south_west", "centre")

#: Moves a careful Minesweeper player walks round to avoid one expected detonation (route choice only).
DETOUR = 10.0


@dataclass(frozen=True)
class Plan:
    """One way to the next goal action, scored on the current PMF (see the module docstring)."""

    path: tuple[int, ...]
    goal: int | None
    p_goal: float
    p_hazard: float
    expected_lost: float
    value: float

    @property
    def moves(self) -> int:
        return len(self.path) - 1

    @property
    def actions(self) -> int:
        """Game turns the plan takes: its moves and the goal action."""
        return self.moves + (self.goal is not None)

    def expected_points(self, found_points: float, lost_points: float) -> float:
        """The game score the plan is expected to add: a find times its chance, less detonations."""
        return found_points * self.p_goal + lost_points * self.expected_lost

    def to_data(self, cell_of) -> dict:
        """The numbers for a log event (cells 0-based, as every event keeps them)."""
        r = lambda x: round(float(x), 4)
        return {"path": [list(cell_of(s)) for s in self.path], "goal": list(cell_of(self.goal)) if self.goal is not None
                else None, "moves": self.moves, "p_goal": r(self.p_goal), "p_hazard": r(self.p_hazard),
                "expected_lost": r(self.expected_lost), "value": r(self.value)}


def human_model(world: SearchWorld, params: HumanParams, goal_action: str = "dig") -> TabularMDP:
    """The human MDP of Eq. 5.2-5.5 on the world's current PMF (what plans are valued in)."""
    return human_mdp(world.map.succ, world.pmf, world.goals_left, params, goal_action)


def score(world: SearchWorld, mdp: TabularMDP, path: tuple[int, ...], goal: int | None) -> Plan:
    """Score ``path`` (consecutive adjacent states from the human's square), ending in the goal action at ``goal``."""
    m = world.map
    value, discount = 0.0, 1.0
    for a, b in pairwise(path):
        value += discount * float(mdp.rewards[m.move_between(a, b), a, 0])
        discount *= mdp.gamma
    if goal is not None:
        value += discount * float(mdp.rewards[GOAL, goal, 0])
    p_hazard = expected_lost = 0.0
    if world.detonate_on_leave:
        left = np.array(sorted(set(path[:-1])), dtype=np.int64)
        p = world.pmf[left] if len(left) else np.zeros(0)
        p_hazard = float(1.0 - np.prod(1.0 - p))
        expected_lost = float(p.sum())
    return Plan(tuple(int(s) for s in path), None if goal is None else int(goal),
                float(world.pmf[goal]) if goal is not None else 0.0, p_hazard, expected_lost, value)


def recommended(world: SearchWorld, mdp: TabularMDP, rec: Recommendation) -> Plan:
    """The recommendation itself, scored like any alternative."""
    return score(world, mdp, rec.path, rec.goal)


def routes(world: SearchWorld, start: int) -> tuple[np.ndarray, np.ndarray]:
    """Careful-route costs and predecessors from ``start`` to every state (see :data:`DETOUR`)."""
    adj = world.map.adjacency.tocoo()
    weight = np.ones(len(adj.row))
    if world.detonate_on_leave:
        weight = weight + DETOUR * world.pmf[adj.row]
    graph = sp.csr_matrix((weight, (adj.row, adj.col)), shape=adj.shape)
    dist, pred = dijkstra(graph, directed=True, indices=int(start), return_predecessors=True)
    return np.asarray(dist, dtype=float), np.asarray(pred, dtype=np.int64)


def _path(pred: np.ndarray, start: int, target: int) -> tuple[int, ...] | None:
    path = [int(target)]
    while path[-1] != start:
        p = int(pred[path[-1]])
        if p < 0:
            return None
        path.append(p)
    return tuple(path[::-1])


def to_square(world: SearchWorld, mdp: TabularMDP, target: int, start: int | None = None,
              tree: tuple[np.ndarray, np.ndarray] | None = None) -> Plan | None:
    """Walk the careful route to ``target`` and take the goal action there; None if it cannot be reached."""
    start = world.human if start is None else int(start)
    _, pred = tree if tree is not None else routes(world, start)
    path = _path(pred, start, target)
    return None if path is None else score(world, mdp, path, target)


def step_then(world: SearchWorld, mdp: TabularMDP, direction: str, rec: Recommendation,
              max_len: int = 400) -> Plan | None:
    """One move ``direction``, then the recommendation's policy from there; None if the move is blocked."""
    here = world.human
    nxt = int(world.map.succ[MOVE_NAMES.index(direction), here])
    if nxt == here:
        return None
    if rec.policy is not None:
        states, _, reached = rollout_to_goal(world.map.succ, rec.policy, nxt, max_len)
        return score(world, mdp, (here, *states), states[-1] if reached else None)
    if rec.goal is None:
        return score(world, mdp, (here, nxt), None)
    return step_to(world, mdp, direction, rec.goal)


def step_to(world: SearchWorld, mdp: TabularMDP, direction: str, target: int) -> Plan | None:
    """One move ``direction``, then the careful route to ``target`` and the goal action there;
    None if the move is blocked or ``target`` cannot be reached from the square it leads to."""
    here = world.human
    nxt = int(world.map.succ[MOVE_NAMES.index(direction), here])
    if nxt == here:
        return None
    rest = to_square(world, mdp, target, start=nxt)
    return None if rest is None else score(world, mdp, (here, *rest.path), target)


def area_states(m: SearchMap, area: str) -> np.ndarray:
    """The states of a named area (one of :data:`AREAS`).

    Raises:
        ValueError: ``area`` is not one of :data:`AREAS`.
    """
    rows, cols = m.cells[:, 0], m.cells[:, 1]
    h, w = m.shape
    north, west = rows * 2 < h, cols * 2 < w
    sides = {"north": north, "south": ~north, "east": ~west, "west": west}
    if area == "centre":
        mask = (rows * 3 >= h) & (rows * 3 < 2 * h) & (cols * 3 >= w) & (cols * 3 < 2 * w)
    elif area.endswith("_half") and area[:-5] in sides:
        mask = sides[area[:-5]]
    elif area in AREAS:
        v, hz = area.split("_")
        mask = sides[v] & sides[hz]
    else:
        raise ValueError(f"unknown area {area!r}; expected one of {', '.join(AREAS)}")
    return np.flatnonzero(mask)


def open_squares(world: SearchWorld, states) -> np.ndarray:
    """The squares of ``states`` that may still hold a target (pmf > 0: not yet settled)."""
    s = np.asarray(sorted({int(x) for x in states}), dtype=np.int64)
    return s[world.pmf[s] > 0] if len(s) else s


def best_in(world: SearchWorld, mdp: TabularMDP, states) -> Plan | None:
    """The best :func:`to_square` plan into an area (highest value; ties: fewer moves, then lower state)."""
    tree = routes(world, world.human)
    best: tuple[tuple[float, int, int], Plan] | None = None
    for s in open_squares(world, states).tolist():
        plan = to_square(world, mdp, s, tree=tree)
        if plan is None:
            continue
        key = (-round(plan.value, 9), plan.moves, s)
        if best is None or key < best[0]:
            best = (key, plan)
    return None if best is None else best[1]


#: Two chances are the same (a tie) when they differ by at most this fraction of the larger: a
#: relative tolerance only, so two small but different chances are never lumped together.
TIE_RTOL = 1e-9


def same_chance(a, b):
    """Whether chances ``a`` and ``b`` tie (elementwise for arrays; see :data:`TIE_RTOL`).

    Example:
        >>> bool(same_chance(0.4, 0.4 + 1e-12)), bool(same_chance(1e-10, 2e-10)), bool(same_chance(0.0, 0.0))
        (True, False, True)
    """
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return np.abs(a - b) <= TIE_RTOL * np.maximum(np.abs(a), np.abs(b))


def above(a: float, b: float) -> bool:
    """``a`` is more than ``b`` and the two do not tie (:func:`same_chance`)."""
    return bool(a > b and not same_chance(a, b))


def _reachable_open(world: SearchWorld, states, dist: np.ndarray) -> np.ndarray:
    """The squares of ``states`` (default: all) that are open (pmf > 0) and reachable (finite ``dist``)."""
    pool = np.arange(world.map.n_states) if states is None else open_squares(world, states)
    return pool[(world.pmf[pool] > 0) & np.isfinite(dist[pool])]


def likeliest(world: SearchWorld, states=None, start: int | None = None,
              tree: tuple[np.ndarray, np.ndarray] | None = None) -> int | None:
    """The open square most likely to hold a target (ties, :func:`same_chance`: the nearest by the
    careful route from ``start``, default the human's square); of ``states`` if given. None if none
    is open and reachable."""
    start = world.human if start is None else int(start)
    dist, _ = tree if tree is not None else routes(world, start)
    candidates = _reachable_open(world, states, dist)
    if not len(candidates):
        return None
    top = world.pmf[candidates].max()
    tied = candidates[same_chance(world.pmf[candidates], top)]
    return int(tied[np.argmin(dist[tied])])


def tied_with(world: SearchWorld, state: int, states=None, start: int | None = None,
              tree: tuple[np.ndarray, np.ndarray] | None = None) -> int:
    """How many open squares reachable from ``start`` (default the human's square), of ``states``
    if given, have the same chance as ``state`` (:func:`same_chance`; ``state`` included if it is one)."""
    start = world.human if start is None else int(start)
    dist, _ = tree if tree is not None else routes(world, start)
    candidates = _reachable_open(world, states, dist)
    return int(np.count_nonzero(same_chance(world.pmf[candidates], world.pmf[int(state)])))


def to_likeliest(world: SearchWorld, mdp: TabularMDP, start: int | None = None) -> Plan | None:
    """The careful route from ``start`` (default the human's square) to the :func:`likeliest` square
    and the goal action there; None if no open square can be reached."""
    start = world.human if start is None else int(start)
    tree = routes(world, start)
    target = likeliest(world, start=start, tree=tree)
    return None if target is None else to_square(world, mdp, target, start=start, tree=tree)


def next_action(world: SearchWorld, plan: Plan, goal_action: str) -> str:
    """The first action of ``plan``: its first move, or the goal action when it starts on its goal."""
    if len(plan.path) < 2:
        return goal_action
    return MOVE_NAMES[world.map.move_between(plan.path[0], plan.path[1])]


def map_step(world: SearchWorld, mdp: TabularMDP, goal_action: str, hot_level: float) -> str | None:
    """What a player who sees only the heatmap does next (the heatmap condition's autoplay step).

    In Minesweeper (leaving a mined square sets it off) they take the goal action where they stand
    if the square is at ``hot_level`` or more, the level at which the game asks before a typed move
    leaves it; otherwise they take the first step of :func:`to_likeliest`. None if no open square
    can be reached (every square is settled, or the open ones are walled off).

    Example:
        >>> import numpy as np
        >>> from coachbot.search.grid import SearchMap
        >>> from coachbot.search.world import SearchWorld, Sensor
        >>> m = SearchMap(np.ones((1, 3), bool))
        >>> w = SearchWorld(m, np.zeros(3, bool), np.array([0.2, 0.1, 0.9]), 0, [0], Sensor(0.1, 0.1), 1,
        ...                 detonate_on_leave=True)
        >>> mdp = human_model(w, HumanParams(), "defuse")
        >>> map_step(w, mdp, "defuse", 0.3), map_step(w, mdp, "defuse", 0.1)
        ('east', 'defuse')
    """
    if world.detonate_on_leave and float(world.pmf[world.human]) >= hot_level:
        return goal_action
    plan = to_likeliest(world, mdp)
    return None if plan is None else next_action(world, plan, goal_action)


__all__ = ["AREAS", "DETOUR", "TIE_RTOL", "Plan", "above", "area_states", "best_in", "human_model", "likeliest", "map_step",
           "next_action", "open_squares", "recommended", "routes", "same_chance", "score", "step_then", "step_to",
           "tied_with", "to_likeliest", "to_square"]
