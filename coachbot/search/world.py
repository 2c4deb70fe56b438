"""The state of a search game, shared by the sessions, the simulated participants and the studies.

A :class:`SearchWorld` holds the true targets (hidden from the team), the shared PMF, the drones
and the human. Its methods are the game's rules: a drone flies one square and takes a noisy
reading (the PMF is updated by Bayes' rule); the human moves one square or takes the goal action
(defuse a mine, dig for treasure), which settles that square. With ``detonate_on_leave`` (the
Minesweeper rule, 5.5.3) leaving a mine square without defusing it sets the mine off: a penalty,
not the end of the game.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from coachbot.search.belief import bayes_update, resolve
from coachbot.search.grid import MOVE_NAMES, SearchMap


@dataclass(frozen=True)
class Sensor:
    """A drone's target detector: false-positive and false-negative rates."""

    fp: float
    fn: float

    def read(self, has_target: bool, rng: np.random.Generator) -> bool:
        """One noisy reading of a cell."""
        return self.verdict(float(rng.random()), has_target)

    def verdict(self, u: float, has_target: bool) -> bool:
        """The reading a uniform draw ``u`` gives: a miss below ``fn`` over a target, a false alarm below ``fp`` elsewhere."""
        return (u >= self.fn) if has_target else (u < self.fp)

    def read_at(self, state: int, has_target: bool, rng: np.random.Generator) -> bool:
        """One noisy reading of square ``state`` (this sensor ignores which square it is)."""
        return self.read(has_target, rng)


@dataclass(frozen=True)
class SeededSensor(Sensor):
    """A detector whose noise is fixed per square and per visit: common random numbers for comparisons.

    The k-th reading of square s draws its uniform from ``default_rng([*seed, s, k])``, so two
    planners that scan the same square the same number of times get the same readings, wherever
    and in whatever order their drones fly. Used on generated tasks (:mod:`coachbot.search.episode`)
    so that planners are compared on the same maps, targets and sensor noise.
    """

    seed: tuple[int, ...] = (0,)
    visits: dict = field(default_factory=dict, compare=False, repr=False)

    def read_at(self, state: int, has_target: bool, rng: np.random.Generator) -> bool:
        k = self.visits.get(state, 0)
        self.visits[state] = k + 1
        return self.verdict(float(np.random.default_rng([*self.seed, int(state), k]).random()), has_target)


@dataclass
class SearchWorld:
    """A search game in progress (mutable; the sessions own one each).

    Attributes:
        map: The traversable cells.
        targets: bool per state: where the targets really are (the team does not know).
        pmf: The team's shared belief, one probability per state.
        human: The human's state.
        drones: Each drone's state.
        sensor: The drones' detector.
        n_targets: Targets at the start (known to the team, as in both games' rules).
        segments: Segment label per state (drone i searches segment i), or None.
        detonate_on_leave: The Minesweeper rule.
    """

    map: SearchMap
    targets: np.ndarray
    pmf: np.ndarray
    human: int
    drones: list[int]
    sensor: Sensor
    n_targets: int
    segments: np.ndarray | None = None
    detonate_on_leave: bool = False
    found: int = 0
    lost: int = 0
    moves: int = 0
    settled: set[int] = field(default_factory=set)

    @property
    def goals_left(self) -> int:
        return self.n_targets - self.found - self.lost

    def drone_step(self, i: int, move: int, rng: np.random.Generator) -> tuple[int, bool]:
        """Fly drone ``i`` one square with ``move`` and read the square below; return (state, reading)."""
        s = int(self.map.succ[move, self.drones[i]])
        self.drones[i] = s
        z = self.sensor.read_at(s, bool(self.targets[s]), rng)
        self.pmf = bayes_update(self.pmf, np.array([s]), np.array([z]), fp=self.sensor.fp, fn=self.sensor.fn)
        return s, z

    def human_move(self, move: int) -> dict:
        """Move the human one square; returns what happened (``moved``, ``detonated``)."""
        before = self.human
        after = int(self.map.succ[move, before])
        detonated = False
        if after != before and self.detonate_on_leave and self.targets[before]:
            detonated = True
            self.targets[before] = False
            self.lost += 1
            self.settled.add(before)
            self.pmf = resolve(self.pmf, before)
        self.human = after
        if after != before:
            self.moves += 1
        return {"moved": after != before, "detonated": detonated, "action": MOVE_NAMES[move]}

    def human_goal_action(self) -> bool:
        """Defuse / dig where the human stands: True if a target was there (it is then removed)."""
        s = self.human
        hit = bool(self.targets[s])
        if hit:
            self.targets[s] = False
            self.found += 1
        self.settled.add(s)
        self.pmf = resolve(self.pmf, s)
        self.moves += 1
        return hit

    def others_cells(self, agent: int) -> np.ndarray:
        """Cells of every agent except drone ``agent`` (-1: the human), for the spread term of Eq. 5.1."""
        states = [d for j, d in enumerate(self.drones) if j != agent]
        if agent != -1:
            states.append(self.human)
        return self.map.cells[np.asarray(states, dtype=np.int64)] if states else np.zeros((0, 2), dtype=np.int64)

    def segment_weight(self, i: int, outside: float) -> np.ndarray | None:
        """Weight of the uncertainty term for drone ``i``: 1 in its segment, ``outside`` elsewhere."""
        if self.segments is None:
            return None
        return np.where(self.segments == i, 1.0, outside)
