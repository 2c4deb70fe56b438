"""One turn of Algorithm 7 for any planner: the drones' steps (lines 3-6) and the human's action (10-11).

A planner has ``drone_move(world, i) -> move`` and ``recommend(world) -> Recommendation``
(:class:`~coachbot.search.mars.FlatMARS`, :class:`~coachbot.search.hmars.HMARS`,
:class:`~coachbot.search.astar.LimitedAStar`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from coachbot.search.grid import MOVE_NAMES
from coachbot.search.mars import Recommendation
from coachbot.search.world import SearchWorld


class Planner(Protocol):
    name: str

    def drone_move(self, world: SearchWorld, i: int) -> int: ...

    def recommend(self, world: SearchWorld) -> Recommendation: ...


@dataclass(frozen=True)
class Scan:
    """One drone reading: which drone, where, and what the detector said."""

    drone: int
    state: int
    reading: bool


def drones_act(world: SearchWorld, planner: Planner, speed: int, rng: np.random.Generator) -> list[Scan]:
    """Every drone takes ``speed`` steps; before each, its MDP is re-solved on the current PMF."""
    scans = []
    for _ in range(speed):
        for i in range(len(world.drones)):
            move = planner.drone_move(world, i)
            s, z = world.drone_step(i, move, rng)
            scans.append(Scan(i, s, z))
    return scans


def human_acts(world: SearchWorld, action: str, goal_action: str) -> dict:
    """Apply the human's action by name (a move or the goal action); return what happened."""
    if action == goal_action:
        hit = world.human_goal_action()
        return {"action": action, "hit": hit, "moved": False, "detonated": False}
    out = world.human_move(MOVE_NAMES.index(action))
    out["hit"] = False
    return out
