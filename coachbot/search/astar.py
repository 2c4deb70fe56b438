"""The non-RL baseline of 5.7.3: limited-horizon multi-objective A*.

Each agent looks only ``horizon`` hops around itself, picks the cell that scores best on its
objectives discounted by distance (a drone: the uncertainty ``0.5 - |0.5 - pmf|`` in its segment
plus the spread from the other agents; the human: the PMF, i.e. the chance of a target), finds a
shortest path there with A* (Manhattan heuristic), and takes its first step. The human's
recommendation is that A* path followed by the goal action.
"""

from __future__ import annotations

import heapq

import numpy as np

from coachbot.search.grid import MOVE_NAMES, SearchMap
from coachbot.search.mars import PlannerConfig, Recommendation
from coachbot.search.rewards import spread_term
from coachbot.search.world import SearchWorld


def astar(m: SearchMap, start: int, goal: int, *, max_expansions: int = 100_000) -> list[int]:
    """A shortest path of states from ``start`` to ``goal`` on the 4-connected map ([] if none).

    Example:
        >>> import numpy as np
        >>> astar(SearchMap(np.ones((2, 3), bool)), 0, 5)
        [0, 1, 2, 5]
    """
    goal_cell = m.cells[goal]

    def h(s: int) -> int:
        return int(abs(m.cells[s, 0] - goal_cell[0]) + abs(m.cells[s, 1] - goal_cell[1]))

    frontier = [(h(start), 0, start)]
    came: dict[int, int] = {start: -1}
    cost = {start: 0}
    expansions = 0
    while frontier and expansions < max_expansions:
        _, g, s = heapq.heappop(frontier)
        if s == goal:
            path = [s]
            while came[path[-1]] != -1:
                path.append(came[path[-1]])
            return path[::-1]
        if g > cost[s]:
            continue
        expansions += 1
        for n in m.succ[:, s].tolist():
            if n != s and g + 1 < cost.get(n, 1 << 60):
                cost[n] = g + 1
                came[n] = s
                heapq.heappush(frontier, (g + 1 + h(n), g + 1, n))
    return []


class LimitedAStar:
    """The baseline planner; same interface as :class:`coachbot.search.mars.FlatMARS`."""

    name = "astar"

    def __init__(self, cfg: PlannerConfig | None = None):
        self.cfg = cfg or PlannerConfig()

    def drone_move(self, world: SearchWorld, i: int) -> int:
        cfg, m = self.cfg, world.map
        pos = world.drones[i]
        d = m.hops(pos, limit=cfg.horizon)
        near = np.flatnonzero(np.isfinite(d) & (d > 0))
        if len(near) == 0:
            return 0
        unc = 0.5 - np.abs(0.5 - world.pmf[near])
        weight = world.segment_weight(i, cfg.outside)
        if weight is not None:
            unc = unc * weight[near]
        h, w = m.shape
        spread = spread_term(m.cells[near], world.others_cells(i), float(np.hypot(h, w)))
        score = (cfg.robot.alpha * unc + cfg.robot.beta * spread) * cfg.robot.gamma ** d[near]
        target = int(near[int(np.argmax(score))])
        path = astar(m, pos, target)
        return m.move_between(path[0], path[1]) if len(path) > 1 else 0

    def recommend(self, world: SearchWorld) -> Recommendation:
        cfg, m = self.cfg, world.map
        pos = world.human
        d = m.hops(pos, limit=cfg.horizon)
        near = np.flatnonzero(np.isfinite(d))
        score = world.pmf[near] * cfg.human.gamma ** d[near]
        target = int(near[int(np.argmax(score))])
        path = astar(m, pos, target)
        moves = tuple(MOVE_NAMES[m.move_between(a, b)] for a, b in zip(path, path[1:]))
        return Recommendation(tuple(path), moves + (cfg.goal_action,), target, float(score.max()),
                              float(world.pmf[target]), phase="astar")
