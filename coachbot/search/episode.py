"""Simulated search episodes on generated maps (the H-MARS study and ``coachbot bench mars``).

:func:`generated_world` builds a map with about ``n_states`` traversable cells, hides targets at a
fixed density, puts the human and the drones at the map's centre and assigns each drone a METIS
segment. :func:`run_episode` plays a fixed step budget with a fully compliant simulated human
(it takes the first recommended action every turn) and reports targets found and per-turn
planning times (drones and recommendation together), with a planner's one-off preparation of the
map (``prepare(world)``, if it has one: H-MARS's METIS partition) timed apart.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from coachbot.search.belief import uniform_prior
from coachbot.search.grid import SearchMap, generate_map
from coachbot.search.mars import PlannerConfig
from coachbot.search.rewards import HumanParams
from coachbot.search.partition import partition
from coachbot.search.turn import Planner, drones_act, human_acts
from coachbot.search.world import SearchWorld, SeededSensor, Sensor


@dataclass(frozen=True)
class EpisodeSettings:
    """The generated-map task: target density, team, sensor, step budget."""

    density: float = 0.01
    drones: int = 4
    speed: int = 3
    fp: float = 0.05
    fn: float = 0.05
    steps: int = 100
    obstacles: float = 0.25


@dataclass
class EpisodeResult:
    planner: str
    states: int
    targets: int
    found: int
    steps: int
    turn_seconds: list[float] = field(default_factory=list)
    setup_seconds: float = 0.0  # the planner's one-off preparation of the map (H-MARS: its METIS regions)

    @property
    def fraction(self) -> float:
        return self.found / self.targets if self.targets else 0.0


def task_config(world: SearchWorld, base: PlannerConfig | None = None) -> PlannerConfig:
    """Planner hyper-parameters for a generated task: the human's Eq. 5.2 penalty starts at 0.2 and
    rises to 1 as targets are found (alpha = 0.8 / targets), with a goal reward beta of 20."""
    from dataclasses import replace

    base = base or PlannerConfig()
    return replace(base, human=HumanParams(alpha=0.8 / max(world.n_targets, 1), beta=20.0, gamma=base.human.gamma))


def task_world(n_states: int, task: int, settings: EpisodeSettings, seed: int = 0) -> SearchWorld:
    """Generated task number ``task`` of about ``n_states`` states: its map, targets and sensor noise.

    Every planner compared on a task plays the same world: the map and targets come from
    ``default_rng([seed, n_states, task])`` and the readings from a :class:`SeededSensor` keyed
    on the same numbers (the k-th reading of a square is the same whoever takes it).
    """
    return generated_world(n_states, np.random.default_rng([seed, n_states, task]), settings,
                           noise=(seed, n_states, task))


def generated_world(n_states: int, rng: np.random.Generator, settings: EpisodeSettings,
                    noise: tuple[int, ...] | None = None) -> SearchWorld:
    """A fresh world on a generated map (deterministic in ``rng``); ``noise`` keys a :class:`SeededSensor`."""
    m = SearchMap(generate_map(n_states, rng, obstacles=settings.obstacles))
    n_targets = max(1, int(round(settings.density * m.n_states)))
    targets = np.zeros(m.n_states, dtype=bool)
    targets[rng.choice(m.n_states, size=n_targets, replace=False)] = True
    centre = np.array(m.shape) // 2
    start = int(np.argmin(((m.cells - centre) ** 2).sum(axis=1)))
    segments = partition(m, settings.drones, seed=0).labels if settings.drones > 1 else None
    if segments is not None and int(segments.max()) + 1 != settings.drones:
        segments = segments % settings.drones
    return SearchWorld(m, targets, uniform_prior(m.n_states, n_targets), start, [start] * settings.drones,
                       Sensor(settings.fp, settings.fn) if noise is None else
                       SeededSensor(settings.fp, settings.fn, tuple(noise)), n_targets, segments=segments)


def run_episode(world: SearchWorld, planner: Planner, settings: EpisodeSettings, rng: np.random.Generator,
                *, goal_action: str = "dig", time_limit: float | None = None) -> EpisodeResult:
    """Play ``settings.steps`` human actions; stop early if a turn's planning exceeds ``time_limit`` seconds."""
    result = EpisodeResult(planner.name, world.map.n_states, world.n_targets, 0, 0)
    prepare = getattr(planner, "prepare", None)
    if prepare is not None:  # once per map, before the first turn; timed apart from the turns
        t0 = time.perf_counter()
        prepare(world)
        result.setup_seconds = time.perf_counter() - t0
    for _ in range(settings.steps):
        t0 = time.perf_counter()
        drones_act(world, planner, settings.speed, rng)
        rec = planner.recommend(world)
        result.turn_seconds.append(time.perf_counter() - t0)
        action = rec.next_action or goal_action
        human_acts(world, action, goal_action)
        result.steps += 1
        if world.goals_left == 0 or (time_limit is not None and result.turn_seconds[-1] > time_limit):
            break
    result.found = world.found
    return result
