"""``coachbot bench hmars-human``: the human's phase 2 in H-MARS, a bounded search vs the whole map.

Each turn, phase 2 picks the region worth most after travel (5.7.2). Searching the whole map for
the hops to every region is the baseline; the bounded search stops once no farther region can
win (``coachbot.search.hmars._travel_scores``). Both play the same episode side by side (same
task, same drone moves, same readings), and every turn's recommendation is compared: the speed-up
is only reported with identical decisions. Timed: the human's recommendation alone.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

SIZES = (10_000, 30_000, 100_000)
QUICK_SIZES = (3_000,)
STEPS, QUICK_STEPS = 40, 10


def compare(n_states: int, steps: int = STEPS, task: int = 1) -> dict[str, Any]:
    """One episode of ``steps`` turns, both planners recommending from the same world each turn."""
    from coachbot.search import hmars  # noqa: PLC0415
    from coachbot.search.episode import EpisodeSettings, drones_act, human_acts, task_world  # noqa: PLC0415
    from coachbot.search.mars import PlannerConfig  # noqa: PLC0415

    settings = EpisodeSettings(steps=steps)
    world = task_world(n_states, task, settings)
    bounded = hmars.HMARS(PlannerConfig(), phase1=False)
    whole = hmars.HMARS(PlannerConfig(), phase1=False, human_horizon=None)
    bounded.prepare(world)
    whole.prepare(world)
    rng = np.random.default_rng([n_states, task])
    times: dict[str, list[float]] = {"whole": [], "bounded": []}
    same, cut, turns = True, 0, 0
    for _ in range(steps):
        drones_act(world, bounded, settings.speed, rng)
        recs = {}
        for name, planner in (("whole", whole), ("bounded", bounded)):
            t0 = time.perf_counter()
            recs[name] = planner.recommend(world)
            times[name].append(time.perf_counter() - t0)
        a, b = recs["whole"], recs["bounded"]
        same = same and (a.path, a.actions, a.goal, a.phase) == (b.path, b.actions, b.goal, b.phase)
        cut += bounded.last_human_searched < whole.last_human_searched
        turns += 1
        human_acts(world, b.next_action or "dig", "dig")
        if world.goals_left == 0:
            break
    med = {k: float(np.median(v)) for k, v in times.items()}
    return {"states": world.map.n_states, "turns": turns, "whole_map_s": round(med["whole"], 5),
            "bounded_s": round(med["bounded"], 5), "speedup": round(med["whole"] / med["bounded"], 2),
            "whole_map_max_s": round(max(times["whole"]), 5), "bounded_max_s": round(max(times["bounded"]), 5),
            "bounded_searches_cut": cut, "same_decisions": same}


def run(quick: bool = False) -> dict[str, Any]:
    sizes, steps = (QUICK_SIZES, QUICK_STEPS) if quick else (SIZES, STEPS)
    rows = [compare(n, steps) for n in sizes]
    return {"benchmark": "hmars-human", "settings": {"turns": steps, "phase1": False, "quick": quick},
            "rows": rows,
            "notes": ["median seconds of the human's recommendation per turn (phase 2 every turn); "
                      "bounded_searches_cut: turns whose search stopped before covering the map"]}
