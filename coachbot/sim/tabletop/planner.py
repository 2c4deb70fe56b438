"""A constrained motion planner over discretised poses of the held cup.

The states are every pose ``(x, y, z, tilt)`` on the world's grid: cell centres on the table,
the listed heights and tilts. From each state the arm may change any of the four coordinates by
one step at once (80 neighbours). A move costs its length in pose space (tilt counted at
``tilt_weight`` cm per degree) plus ``demo_weight`` times how far the new pose is from the
demonstrated motion: the skill's learned cost, which is what makes the trained skill repeat its
demonstration, faults included. Collisions (the cup inside an object) are forbidden.

PARSEC's constraints remove the poses where they do not hold (all poses, or only the pouring
ones when the skill says ``constrain_while = "pouring"``). Dijkstra (scipy) then finds the
cheapest path from the start to any goal pose; ties go to the lowest state index, so plans are
deterministic.

Example (the handoff file's planner: the trained motion tips the cup, upright(cup) does not)::

    planner = Planner(load_tabletop("domains/tabletop/handoff.toml"))
    max(p[3] for p in planner.plan(()).poses)                       # 90.0
    max(p[3] for p in planner.plan((Constraint("upright", ("cup",)),)).poses)   # 0.0
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from itertools import product

import numpy as np

from coachbot.parsec.vocabulary import Constraint
from coachbot.sim.tabletop.constraints import _over, _shape, holds
from coachbot.sim.tabletop.domain import Pose, TabletopDomain

#: Added to every move so no edge weighs exactly 0 (scipy drops explicit zeros).
_TINY = 1e-6


@dataclass(frozen=True)
class Plan:
    """A path of poses from the start to a goal pose, or no path (``poses`` empty).

    Attributes:
        states: The planner's state index of each pose.
    """

    poses: tuple[Pose, ...]
    cost: float
    states: tuple[int, ...] = ()

    @property
    def found(self) -> bool:
        return bool(self.poses)


class Planner:
    """Plans the domain's skill under constraints. Build once per domain; :meth:`plan` is cheap."""

    def __init__(self, domain: TabletopDomain):
        self.domain = domain
        w, skill = domain.world, domain.skill
        xs = np.arange(w.cell / 2, w.width, w.cell)
        ys = np.arange(w.cell / 2, w.depth, w.cell)
        self.axes = (xs, ys, np.array(w.heights), np.array(w.tilts))
        self.shape = tuple(len(a) for a in self.axes)
        grids = np.meshgrid(*self.axes, indexing="ij")
        self.poses = np.stack([g.ravel() for g in grids], axis=1)  # (n, 4), C order = state index
        n = len(self.poses)
        scale = np.array([1.0, 1.0, 1.0, skill.tilt_weight])
        feats = self.poses * scale
        self.deviation = _deviation(feats, np.array(skill.demonstration) * scale)
        self.free = ~self._collides()
        self.goal = self._goal_mask()
        self.start = self.index(skill.start)
        self.pouring = self.poses[:, 3] > w.spill_angle
        # Every move to a neighbouring pose, as flat arrays (built once).
        idx = np.stack(np.unravel_index(np.arange(n), self.shape), axis=1)
        src, dst = [], []
        for step in product((-1, 0, 1), repeat=4):
            if not any(step):
                continue
            j = idx + np.array(step)
            ok = np.all((j >= 0) & (j < np.array(self.shape)), axis=1)
            src.append(np.nonzero(ok)[0])
            dst.append(np.ravel_multi_index(tuple(j[ok].T), self.shape))
        self.src, self.dst = np.concatenate(src), np.concatenate(dst)
        length = np.linalg.norm(feats[self.dst] - feats[self.src], axis=1)
        self.cost = length + skill.demo_weight * self.deviation[self.dst] + _TINY

    def index(self, pose: Pose) -> int:
        """The state nearest to ``pose``."""
        parts = [int(np.argmin(np.abs(axis - v))) for axis, v in zip(self.axes, pose)]
        return int(np.ravel_multi_index(tuple(parts), self.shape))

    def allowed(self, constraints: tuple[Constraint, ...]) -> np.ndarray:
        """The poses the planner may use under ``constraints``."""
        ok = self.free.copy()
        scope = np.ones(len(self.poses), bool) if self.domain.skill.constrain_while == "always" else self.pouring
        for c in constraints:
            ok &= ~scope | holds(c, self.domain.world, self.poses)
        return ok

    def plan(self, constraints: tuple[Constraint, ...]) -> Plan:
        """The cheapest path to a goal pose using only allowed poses (an empty plan if there is none)."""
        from scipy.sparse import csr_matrix  # noqa: PLC0415  (scipy.sparse is light, csgraph less so)
        from scipy.sparse.csgraph import dijkstra  # noqa: PLC0415

        ok = self.allowed(constraints)
        if not ok[self.start]:
            return Plan((), float("inf"))
        keep = ok[self.src] & ok[self.dst]
        n = len(self.poses)
        graph = csr_matrix((self.cost[keep], (self.src[keep], self.dst[keep])), shape=(n, n))
        dist, pred = dijkstra(graph, directed=True, indices=self.start, return_predecessors=True)
        goals = np.nonzero(self.goal & ok & np.isfinite(dist))[0]
        if len(goals) == 0:
            return Plan((), float("inf"))
        end = int(goals[np.argmin(dist[goals])])
        path = [end]
        while path[-1] != self.start:
            path.append(int(pred[path[-1]]))
        path.reverse()
        return Plan(tuple(tuple(float(v) for v in self.poses[i]) for i in path), float(dist[end]), tuple(path))

    # ------------------------------------------------------------------ the world's fixed masks
    def _collides(self) -> np.ndarray:
        w = self.domain.world
        cup = _shape(w, w.held, self.poses)
        hit = np.zeros(len(self.poses), bool)
        for name, thing in w.things.items():
            if thing.kind in ("held", "surface", "person"):
                continue
            obj = _shape(w, name, self.poses)
            hit |= _over(cup, _grown(obj, w.cup_radius)) & (cup.bottom < obj.top)
        return hit

    def _goal_mask(self) -> np.ndarray:
        g, w, p = self.domain.skill.goal, self.domain.world, self.poses
        ok = np.ones(len(p), bool)
        if g.near is not None:
            t = w.things[g.near]
            ok &= np.hypot(p[:, 0] - t.at[0], p[:, 1] - t.at[1]) <= g.within
        if g.at is not None:
            ok &= np.hypot(p[:, 0] - g.at[0], p[:, 1] - g.at[1]) <= g.within
        for col, low, high in ((2, g.min_height, g.max_height), (3, g.min_tilt, g.max_tilt)):
            if low is not None:
                ok &= p[:, col] >= low
            if high is not None:
                ok &= p[:, col] <= high
        return ok


def _grown(shape, margin: float):
    """An object's footprint grown by the cup's radius (the cup's centre may not enter it)."""
    if shape.radius is not None:
        return replace(shape, radius=shape.radius + margin)
    return replace(shape, half=(shape.half[0] + margin, shape.half[1] + margin))


def _deviation(feats: np.ndarray, keyframes: np.ndarray, step: float = 1.0) -> np.ndarray:
    """Distance from each pose to the demonstrated motion (keyframes joined by straight lines)."""
    samples = [keyframes[:1]]
    for a, b in zip(keyframes[:-1], keyframes[1:]):
        k = max(1, int(np.ceil(np.linalg.norm(b - a) / step)))
        samples.append(a + (b - a) * (np.arange(1, k + 1)[:, None] / k))
    dense = np.concatenate(samples)
    d2 = ((feats[:, None, :] - dense[None, :, :]) ** 2).sum(axis=2)
    return np.sqrt(d2.min(axis=1))
