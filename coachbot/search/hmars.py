"""H-MARS (5.7): MARS over a two-level spatial hierarchy of METIS regions, in three phases.

Every agent decision (a drone's next move, the human's recommendation) goes through:

1. **Local window search.** The MDP (Eq. 5.1 or Eq. 5.2-5.5) restricted to the states within
   ``window`` hops of the agent. If it finds enough there (a drone: a cell whose uncertainty
   ``0.5 - |0.5 - pmf|`` reaches ``robot_threshold``; the human: a plan that digs where the PMF
   reaches ``human_threshold``), its action is taken. This catches targets just across a region
   boundary, which phase 2 would charge a whole region's travel for.
2. **Inter-regional search.** Regions are states, valued in the agent's own MDP's terms. The
   human: the expected targets its next goal action can find there (the PMF of the region's best
   square: a recommendation ends with one dig) less :func:`human_travel` per hop to the region's
   nearest cell, Eq. 5.2's step penalty over its goal reward. A drone: the region's mean
   uncertainty (what a step there scans) discounted by Eq. 5.1's ``gamma`` per hop to it
   (:func:`_discounted_scores`) and by the human MDP's ``gamma`` per hop from the human to it
   (``robot_human_gamma``): a reading is worth what the human can still dig of it, so drones
   confirm targets where the human can reach them. Explicit ``human_travel`` / ``robot_travel`` and
   ``human_region_value="sum"`` give the earlier linear scores (summed PMF / uncertainty less a
   fixed cost per hop). If another region scores best, the agent is routed to that region's
   nearest cell (for the human the recommendation then continues with a phase-3 plan inside the
   new region, so it still ends with the goal action).
3. **Intra-regional search.** The MDP restricted to the agent's current region.

Each MDP solved is a window or a region, about sqrt(S) states, so a turn costs about
O(sqrt(S)) value-iteration work plus one breadth-first search of the map, instead of O(S).
``phase1=False`` gives the thesis's ablation "H-MARS without phase 1".
"""

from __future__ import annotations

from typing import cast

import numpy as np

from coachbot.planning.solve import value_iteration
from coachbot.search.mars import PlannerConfig, Recommendation, make_recommendation
from coachbot.search.partition import Regions, default_parts, partition
from coachbot.search.rewards import human_mdp, robot_mdp, spread_term
from coachbot.search.world import SearchWorld


#: Phase 2's search horizon for a drone: regions whose discount ``gamma ** hops`` is below this are
#: only looked at if nothing nearer is worth more than they could be (see :func:`_discounted_scores`).
REACH_PRECISION = 1e-3
#: Phase 2's first search horizon for the human (hops); see :func:`_travel_scores`.
HUMAN_HORIZON = 32


def sub_succ(succ: np.ndarray, states: np.ndarray, n_states: int) -> np.ndarray:
    """The successor table restricted to ``states`` (local indices); a move leaving them stays put.

    Example:
        >>> import numpy as np
        >>> succ = np.array([[0, 1, 2], [0, 1, 2], [1, 2, 2], [0, 0, 1]])
        >>> sub_succ(succ, np.array([1, 2]), 3).tolist()
        [[0, 1], [0, 1], [1, 1], [0, 0]]
    """
    local = np.full(n_states, -1, dtype=np.int64)
    local[states] = np.arange(len(states))
    nxt = local[succ[:, states]]
    return np.where(nxt >= 0, nxt, np.arange(len(states))[None, :])


class HMARS:
    """The hierarchical planner; same interface as :class:`coachbot.search.mars.FlatMARS`."""

    def __init__(self, cfg: PlannerConfig | None = None, *, phase1: bool = True,
                 human_horizon: int | None = HUMAN_HORIZON):
        self.cfg = cfg or PlannerConfig()
        self.human_horizon = human_horizon  # None: the human's phase 2 searches the whole map
        self.last_human_searched = 0  # squares the last phase-2 search reached (for the benchmark)
        if self.cfg.human_region_value not in ("best", "sum"):
            raise ValueError(f"human_region_value must be 'best' or 'sum', got {self.cfg.human_region_value!r}")
        self.phase1 = phase1
        self.name = "hmars" if phase1 else "hmars-no-phase1"
        self._regions: Regions | None = None
        self._map_id: int | None = None
        self.last_phase: dict[int, str] = {}
        self._components: np.ndarray | None = None
        self._components_key: int | None = None
        self._reach_key: tuple | None = None
        self._reach = np.zeros(0)

    def prepare(self, world: SearchWorld) -> None:
        """Partition the map before the first turn (the thesis computes regions once per environment)."""
        self.regions(world)

    def regions(self, world: SearchWorld) -> Regions:
        """The map's METIS regions, computed once per map."""
        if self._regions is None or self._map_id != id(world.map):
            parts = self.cfg.regions or default_parts(world.map.n_states)
            self._regions = partition(world.map, parts)
            self._map_id = id(world.map)
        return self._regions

    # ------------------------------------------------------------------ drones
    def drone_move(self, world: SearchWorld, i: int) -> int:
        cfg, m = self.cfg, world.map
        pos = world.drones[i]
        weight = world.segment_weight(i, cfg.outside)
        unc = 0.5 - np.abs(0.5 - world.pmf)
        if weight is not None:
            unc = unc * weight
        if self.phase1:
            d = m.hops(pos, limit=cfg.window)
            window = np.flatnonzero(np.isfinite(d))
            if unc[window].max(initial=0.0) >= cfg.robot_threshold:
                self.last_phase[i] = "local"
                return self._robot_solve(world, i, window, weight)
        regions = self.regions(world)
        here = int(regions.labels[pos])
        if cfg.robot_travel is None:
            rate = regions.sums(unc) / regions.sizes
            near = cfg.human.gamma if cfg.robot_human_gamma is None else cfg.robot_human_gamma
            if near < 1.0:  # a reading is worth what the human can still dig of it
                rate = rate * near ** self._human_reach(world, regions)
            dist, pred, score = _discounted_scores(m, pos, regions, rate, cfg.robot.gamma)
            best = int(np.argmax(score))
            best = here if score[here] >= score[best] else best
        else:
            dist, pred = m.hops_tree(pos)
            best = self._best_region(regions, regions.sums(unc), dist, cfg.robot_travel, here)
        if best != here:
            self.last_phase[i] = "travel"
            return _first_move(m, pos, _nearest_in(regions, best, dist), pred)
        self.last_phase[i] = "region"
        return self._robot_solve(world, i, regions.states[here], weight)

    def _human_reach(self, world: SearchWorld, regions: Regions) -> np.ndarray:
        """Hops from the human to each region's nearest square (one search per human position, not per drone step)."""
        key = (id(world.map), world.human)
        if self._reach_key != key:
            self._reach = regions.min_per_region(world.map.hops(world.human))  # inf: unreachable, worth 0
            self._reach_key = key
        return self._reach

    def _reachable(self, world: SearchWorld, regions: Regions) -> np.ndarray:
        """bool per region: some of its squares are connected to the human's (components once per map)."""
        if self._components_key != id(world.map):
            self._components = world.map.components()
            self._components_key = id(world.map)
        out = np.zeros(regions.n, bool)
        components = cast(np.ndarray, self._components)
        out[regions.labels[components == components[world.human]]] = True
        return out

    def _robot_solve(self, world: SearchWorld, i: int, states: np.ndarray, weight: np.ndarray | None) -> int:
        m, cfg = world.map, self.cfg
        succ = sub_succ(m.succ, states, m.n_states)
        h, w = m.shape
        spread = spread_term(m.cells[states], world.others_cells(i), float(np.hypot(h, w)))
        mdp = robot_mdp(succ, world.pmf[states], cfg.robot, spread=spread,
                        weight=None if weight is None else weight[states])
        sol = value_iteration(mdp, tol=cfg.tol)
        local = int(np.searchsorted(states, world.drones[i]))
        return int(sol.policy[local])

    # ------------------------------------------------------------------ human
    def recommend(self, world: SearchWorld) -> Recommendation:
        cfg, m = self.cfg, world.map
        pos = world.human
        if self.phase1:
            d = m.hops(pos, limit=cfg.window)
            rec = self._human_solve(world, np.flatnonzero(np.isfinite(d)), pos, "local")
            if rec.goal is not None and rec.goal_prob >= cfg.human_threshold:
                return rec
        regions = self.regions(world)
        here = int(regions.labels[pos])
        worth = regions.max_per_region(world.pmf) if cfg.human_region_value == "best" else regions.sums(world.pmf)
        travel = human_travel(cfg, world.goals_left)
        dist, pred, score = _travel_scores(m, pos, regions, worth, travel, self._reachable(world, regions),
                                           self.human_horizon)
        self.last_human_searched = int(np.isfinite(dist).sum())
        best = int(np.argmax(score))
        best = here if score[here] >= score[best] else best
        if best == here:
            return self._human_solve(world, regions.states[here], pos, "region")
        entry = _nearest_in(regions, best, dist)
        way = m.path_to(pos, entry, pred)
        inner = self._human_solve(world, regions.states[best], entry, "travel")
        moves = tuple(_move_name(m, a, b) for a, b in zip(way, way[1:]))
        return Recommendation(tuple(way[:-1]) + inner.path, moves + inner.actions, inner.goal, inner.value,
                              inner.goal_prob, phase="travel")

    def _human_solve(self, world: SearchWorld, states: np.ndarray, start: int, phase: str) -> Recommendation:
        m, cfg = world.map, self.cfg
        succ = sub_succ(m.succ, states, m.n_states)
        mdp = human_mdp(succ, world.pmf[states], world.goals_left, cfg.human, cfg.goal_action)
        sol = value_iteration(mdp, tol=cfg.tol)
        return make_recommendation(world, succ, states, sol.policy, sol.values, int(np.searchsorted(states, start)),
                                   cfg, phase)

    @staticmethod
    def _best_region(regions: Regions, value: np.ndarray, dist: np.ndarray, travel: float, here: int) -> int:
        """Phase 2: the region worth most after the travel cost to its nearest cell (ties: stay)."""
        score = _minus_travel(regions, value, dist, travel)
        best = int(np.argmax(score))
        return here if score[here] >= score[best] else best


def _minus_travel(regions: Regions, value: np.ndarray, dist: np.ndarray, travel: float) -> np.ndarray:
    """Each region's value less ``travel`` per hop to its nearest cell (-inf: not reached)."""
    reach = regions.min_per_region(dist)
    return np.where(np.isfinite(reach), value - travel * np.where(np.isfinite(reach), reach, 0.0), -np.inf)


def _travel_scores(m, pos: int, regions: Regions, value: np.ndarray, travel: float, reachable: np.ndarray,
                   horizon: int | None = HUMAN_HORIZON) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Phase 2 for the human: :func:`_minus_travel` from a search that stops as soon as it can.

    A region more than ``L`` hops away scores at most ``max(value) - travel * (L + 1)``; once a
    region within ``L`` scores strictly more, no farther region can win or tie, so the choice is the
    whole map's. With free travel (``travel == 0``, while many targets are left) every ``reachable``
    region scores its value wherever it is, and the search only has to reach the best one. The
    horizon starts at ``horizon`` hops and grows fourfold (None, or a negative travel cost, searches
    the whole map at once). Returns (hops, predecessors, scores; the scores are the whole map's).

    Example:
        >>> import numpy as np
        >>> from coachbot.search.grid import SearchMap
        >>> from coachbot.search.partition import _regions
        >>> m = SearchMap(np.ones((1, 300), bool))
        >>> r = _regions(np.repeat([0, 1, 2], 100))
        >>> everywhere = np.ones(3, bool)
        >>> dist, _, score = _travel_scores(m, 0, r, np.array([0.2, 0.9, 0.5]), 0.01, everywhere)
        >>> # region 1 is 100 hops away (worth 0.9 - 1.0); region 2, 200 away, cannot beat region 0
        >>> [round(float(x), 3) for x in score], bool(np.isinf(dist[-1]))
        ([0.2, -0.1, -inf], True)
        >>> dist, _, score = _travel_scores(m, 0, r, np.array([0.2, 0.9, 0.5]), 0.0, everywhere)
        >>> score.tolist(), float(dist[100]), bool(np.isinf(dist[-1]))  # free travel: searched to region 1
        ([0.2, 0.9, 0.5], 100.0, True)
    """
    limit = horizon if travel >= 0 else None
    free = np.where(reachable, value, -np.inf) if travel == 0 else None
    while True:
        dist, pred = m.hops_tree(pos, limit=limit)
        if free is not None:  # done once the best region is reached (its nearest square is then exact)
            if limit is None or np.isfinite(dist[regions.states[int(np.argmax(free))]]).any():
                return dist, pred, free
        else:
            score = _minus_travel(regions, value, dist, travel)
            if limit is None or score.max() > value.max(initial=0.0) - travel * (limit + 1):
                return dist, pred, score
        limit = limit * 4 if limit * 4 < m.n_states else None


def _discounted_scores(m, pos: int, regions: Regions, rate: np.ndarray, gamma: float
                       ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Phase 2 for a drone: each region's per-step uncertainty, discounted over the hops there.

    Regions as states of Eq. 5.1: a drone scans one square per step, so a region pays about its
    mean uncertainty per step, from the step it arrives; arriving ``d`` hops later discounts that
    stream by ``gamma ** d`` (the MDP's own discount). Unlike a summed uncertainty less a fixed
    cost per hop, this does not depend on region size, so it behaves the same at 1k and 100k states.

    The breadth-first search from the drone stops at :data:`REACH_PRECISION`'s horizon (``gamma ** L``
    below 0.1%): a region beyond it is worth at most ``max(rate) * gamma ** (L + 1)``, so if a
    region within it scores more, the answer is the same as the whole map's; otherwise the search
    is redone over the whole map. Returns (hops, predecessors, score per region; -inf: not reached).

    Example:
        >>> import numpy as np
        >>> from coachbot.search.grid import SearchMap
        >>> from coachbot.search.partition import _regions
        >>> m = SearchMap(np.ones((1, 12), bool))
        >>> r = _regions(np.repeat([0, 1, 2], 4))
        >>> _, _, score = _discounted_scores(m, 0, r, np.array([0.004, 0.01, 0.01]), 0.5)
        >>> [round(float(x), 6) for x in score]  # region 1 is 4 hops away, region 2 eight
        [0.004, 0.000625, 3.9e-05]
    """
    limit = int(np.ceil(np.log(REACH_PRECISION) / np.log(gamma))) if 0.0 < gamma < 1.0 else None
    for lim in (limit, None) if limit is not None else (None,):
        dist, pred = m.hops_tree(pos, limit=lim)
        reach = regions.min_per_region(dist)
        score = np.where(np.isfinite(reach), rate * gamma ** np.where(np.isfinite(reach), reach, 0.0), -np.inf)
        if lim is None or score.max() >= rate.max(initial=0.0) * gamma ** (lim + 1):
            break
    return dist, pred, score


def human_travel(cfg: PlannerConfig, goals_left: float) -> float:
    """Phase 2's travel cost per hop for the human, in expected targets.

    Eq. 5.2-5.5 charge ``penalty = 1 - alpha * goals_left`` per step and pay ``beta`` per target
    dug, so a hop costs ``penalty / beta`` targets; it rises as targets are found, as the MDP's
    own step penalty does (a negative penalty, many targets left, makes travel free).

    Example:
        >>> from coachbot.search.rewards import HumanParams
        >>> round(human_travel(PlannerConfig(human=HumanParams(alpha=0.08, beta=20.0)), 10), 6)
        0.01
    """
    if cfg.human_travel is not None:
        return float(cfg.human_travel)
    penalty = 1.0 - cfg.human.alpha * float(goals_left)
    return max(penalty, 0.0) / cfg.human.beta if cfg.human.beta > 0 else 0.0


def _nearest_in(regions: Regions, region: int, dist: np.ndarray) -> int:
    states = regions.states[region]
    return int(states[int(np.argmin(dist[states]))])


def _first_move(m, pos: int, target: int, pred: np.ndarray) -> int:
    path = m.path_to(pos, target, pred)
    return m.move_between(path[0], path[1]) if len(path) > 1 else 0


def _move_name(m, a: int, b: int) -> str:
    from coachbot.search.grid import MOVE_NAMES

    return MOVE_NAMES[m.move_between(a, b)]
