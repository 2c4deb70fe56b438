"""SPEAR benchmark (c): episodic reward before and after the coach's SPEAR updates (thesis Fig. 3.11).

Each episode is a fresh generated 25x25 building. The same building and seed are played twice
through the real evacuation session: once with the coach silent (the evacuee acts on what it
explored: "before") and once with the coach giving SPEAR updates ("after"). Deterministic and 85%
stochastic (slip 0.15) buildings are run apart.
"""

from __future__ import annotations

import statistics
import time
from typing import Any

import numpy as np

from coachbot.session.evacuation import EvacuationSession
from coachbot.session.turns import UserTurn
from coachbot.sim.evacuation.building import parse_building
from coachbot.sim.evacuation.generate import generate_building

MAP = {"height": 25, "width": 25, "rooms": 5, "hallways": 15, "exits": 3, "fires": 4}


def episode_return(building, seed: int, condition: str) -> float:
    """Play one evacuation session to its end with the coach in ``condition``; return the evacuee's return."""
    session = EvacuationSession(building, seed=seed, condition=condition)
    session.start()
    while not session.finished:
        session.step(UserTurn.tick())
    assert session.evacuee is not None
    return session.evacuee.total


def run_episodes(episodes: int, slip: float, seed: int = 0) -> dict[str, Any]:
    """Return the before/after row for ``episodes`` buildings with the given slip."""
    rng = np.random.default_rng(seed)
    before, after, seconds = [], [], []
    for i in range(episodes):
        text = generate_building(rng, slip=slip, name=f"bench building {i}", **MAP)
        building = parse_building(text, f"<bench {i}>")
        before.append(episode_return(building, i, "silent"))
        t0 = time.perf_counter()
        after.append(episode_return(building, i, "coach"))
        seconds.append(time.perf_counter() - t0)
    return {
        "method": "spear-update", "variant": "stochastic (85%)" if slip else "deterministic",
        "episodes": episodes, "states": MAP["height"] * MAP["width"],
        "seconds": statistics.median(seconds),  # one coached episode, SPEAR run every step
        "reward_before": statistics.fmean(before), "reward_after": statistics.fmean(after),
        "sd_before": statistics.pstdev(before), "sd_after": statistics.pstdev(after),
        "improved": sum(a > b for a, b in zip(after, before)), "worse": sum(a < b for a, b in zip(after, before)),
    }


def rows(*, quick: bool = False) -> list[dict[str, Any]]:
    """Part (c) rows: 100 episodes each (5 with ``quick``), deterministic then stochastic."""
    n = 5 if quick else 100
    return [run_episodes(n, 0.0, seed=1), run_episodes(n, 0.15, seed=2)]
