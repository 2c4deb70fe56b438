"""The simulated evacuee of thesis 3.2.5.1.

Before the fire, the evacuee explores the hazard-free building in a number of episodes, each from
a random cell. It learns the exits it comes near. During the evacuation it knows only those exits
and nothing of the fires, and it takes the shortest way to the closest exit it knows: the greedy
policy of its believed reward (+100 at known exits, -1 a step). Each warning it hears adds the
described cells to the fires it believes in, and it re-plans.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from coachbot.sim.evacuation.building import Building, Cell
from coachbot.sim.evacuation.world import Belief
from coachbot.sim.progress import Progress

#: An exit is discovered when the explorer passes within this many cells of it (Chebyshev distance).
SIGHT = 2
#: Probability that an exploring step keeps the previous heading (a persistent random walk).
PERSISTENCE = 0.75

_STEPS = ((-1, 0), (1, 0), (0, 1), (0, -1))


@dataclass(frozen=True)
class Exploration:
    """What the evacuee saw while exploring.

    Attributes:
        exits: Ids of the exits discovered, in discovery order.
        visited: Number of distinct cells visited.
        episodes: Number of exploration episodes.
        fallback: True if no exit was discovered and the evacuee was given the exit nearest its start.
    """

    exits: tuple[str, ...]
    visited: int
    episodes: int
    fallback: bool


def explore(building: Building, rng: np.random.Generator) -> Exploration:
    """Run the evacuee's hazard-free exploration episodes and return what it discovered.

    Each episode starts on a random passable cell and takes ``exploration_steps`` persistent
    random-walk steps. If nothing is found, the evacuee knows the exit nearest its start (the door
    it came in by), so it always has somewhere to go.
    """
    cells = building.passable_cells()
    passable = {c for c in cells}
    exit_cells = {e.cell: e.id for e in building.exits}
    found: list[str] = []
    visited: set[Cell] = set()
    for _ in range(building.coach.exploration_episodes):
        r, c = cells[int(rng.integers(len(cells)))]
        heading = int(rng.integers(4))
        for _ in range(building.coach.exploration_steps):
            visited.add((r, c))
            for cell, eid in exit_cells.items():
                if eid not in found and max(abs(cell[0] - r), abs(cell[1] - c)) <= SIGHT:
                    found.append(eid)
            if rng.random() > PERSISTENCE:
                heading = int(rng.integers(4))
            dr, dc = _STEPS[heading]
            if (r + dr, c + dc) in passable and (r + dr, c + dc) not in exit_cells:
                r, c = r + dr, c + dc
            else:
                heading = int(rng.integers(4))
    fallback = not found
    if fallback:
        sr, sc = building.start
        nearest = min(building.exits, key=lambda e: (abs(e.cell[0] - sr) + abs(e.cell[1] - sc), e.id))
        found.append(nearest.id)
    return Exploration(tuple(found), len(visited), building.coach.exploration_episodes, fallback)


@dataclass(frozen=True)
class EvacueeState(Progress):
    """The evacuee during an evacuation: where it is and what it believes (its outcome, once finished:
    ``"exit"``, ``"fire"``, ``"timeout"`` or ``"quit"``)."""

    position: Cell
    belief: Belief


def initial_state(building: Building, exploration: Exploration) -> EvacueeState:
    return EvacueeState(building.start, Belief(frozenset(exploration.exits)))
