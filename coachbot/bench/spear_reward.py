"""SPEAR benchmark (c): episodic reward before and after the coach's SPEAR updates (thesis Fig. 3.11).

Each episode is a fresh generated building. The same building and seed are played through the real
evacuation session once with the coach silent (the evacuee acts on what it explored: "before") and
once per update style: ``coach`` (relaxed cover, C3), ``baseline`` (the same cover in the thesis's
words), ``exact`` (C2) and ``raw`` (C1). A fully informed evacuee (the optimal policy of the true
building, on the same world random stream) gives the ceiling. Per variant (25x25 and 40x40,
deterministic and 85% stochastic, fires across the shortest route or uniformly at random) each style
gets a row: how many episodes it improved on silence, made worse, and left trapped (a timeout).

What the numbers assume: the simulated evacuee of thesis 3.2.5.1 (it knows only the exits it found
while exploring, believes every update exactly, and re-plans optimally), and a coach that knows
which exits it found (read from the simulator, see docs/spear.md).
"""

from __future__ import annotations

import statistics
import time
from typing import Any

import numpy as np

#: Generated maps per size (the 25x25 bench map and the thesis's 40x40 example).
MAPS = {25: {"height": 25, "width": 25, "rooms": 5, "hallways": 15, "exits": 3, "fires": 4},
        40: {"height": 40, "width": 40, "rooms": 10, "hallways": 40, "exits": 5, "fires": 6}}
#: The update styles compared with silence, and the thesis's name for each.
STYLES = {"coach": "C3", "baseline": "C3 baseline words", "exact": "C2", "raw": "C1"}
SLIPS = (0.0, 0.15)
PLACEMENTS = ("route", "uniform")
EPISODES = 200


def _building(size: int, slip: float, placement: str, i: int):
    from coachbot.sim.evacuation.building import parse_building
    from coachbot.sim.evacuation.generate import generate_building

    seed = (size, int(round(slip * 100)), PLACEMENTS.index(placement), i)
    text = generate_building(np.random.default_rng(seed), slip=slip, name=f"bench building {i}",
                             fire_placement=placement, **MAPS[size])
    return parse_building(text, f"<bench {size}x{size} {placement} {i}>")


def play(building, seed: int, condition: str) -> dict[str, Any]:
    """Play one evacuation session to its end with the coach in ``condition``."""
    from coachbot.scenarios.evacuation.session import EvacuationSession
    from coachbot.session.turns import UserTurn

    session = EvacuationSession(building, seed=seed, condition=condition)
    events = session.start()
    t0 = time.perf_counter()
    while not session.finished:
        events += session.step(UserTurn.tick())
    seconds = time.perf_counter() - t0
    assert session.evacuee is not None
    spoken = sum(1 for e in events if e.kind == "decision" and e.data["speak"])
    return {"return": session.evacuee.total, "outcome": session.evacuee.outcome, "updates": spoken,
            "seconds": seconds}


def informed_return(building, seed: int) -> float:
    """The return of an evacuee who knows every exit and fire, on the session's own world stream."""
    from coachbot.planning.rollout import step
    from coachbot.sim.evacuation.world import EvacuationWorld

    world = EvacuationWorld(building)
    rng = np.random.default_rng(seed).spawn(5)[1]  # the stream EvacuationSession moves the world with
    policy, mdp = world.policy(world.true_belief), world.grid.mdp
    state, total = world.grid.state_of(building.start), 0.0
    for _ in range(building.dynamics.max_steps):
        if mdp.terminal[state]:
            break
        state, reward, _ = step(mdp, state, int(policy[state]), rng)
        total += reward
    return total


def episode(task: tuple[int, float, str, int]) -> dict[str, Any]:
    """One building, played silent, in every style, and fully informed."""
    size, slip, placement, i = task
    building = _building(size, slip, placement, i)
    out = {c: play(building, i, c) for c in ("silent", *STYLES)}
    out["informed"] = informed_return(building, i)
    return out


def run_variant(size: int, slip: float, placement: str, episodes: int, workers: int | None = None) -> list[dict]:
    """The rows of one variant: one per update style, each against silence on the same buildings."""
    from coachbot.pool import pool_map

    results = pool_map(episode, [(size, slip, placement, i) for i in range(episodes)], workers)
    before = [r["silent"]["return"] for r in results]
    informed = [r["informed"] for r in results]
    variant = f"{size}x{size} {'deterministic' if not slip else f'{100 - 100 * slip:g}% stochastic'}, " \
              f"fires {'across the route' if placement == 'route' else 'uniform'}"
    rows = []
    for condition, name in STYLES.items():
        after = [r[condition]["return"] for r in results]
        mean_after, mean_informed = statistics.fmean(after), statistics.fmean(informed)
        rows.append({
            "method": "spear-update", "variant": variant, "style": f"{condition} ({name})", "episodes": episodes,
            "states": size * size, "seconds": statistics.median(r[condition]["seconds"] for r in results),
            "reward_before": round(statistics.fmean(before), 2), "reward_after": round(mean_after, 2),
            "reward_informed": round(mean_informed, 2),
            "after_vs_informed": round(mean_after / mean_informed, 3) if mean_informed else None,
            "sd_before": round(statistics.pstdev(before), 2), "sd_after": round(statistics.pstdev(after), 2),
            "improved": sum(a > b for a, b in zip(after, before)), "worse": sum(a < b for a, b in zip(after, before)),
            "trapped": sum(r[condition]["outcome"] == "timeout" for r in results),
            "trapped_silent": sum(r["silent"]["outcome"] == "timeout" for r in results),
            "updates_per_episode": round(statistics.fmean(r[condition]["updates"] for r in results), 2),
        })
    return rows


def rows(*, quick: bool = False, workers: int | None = None) -> list[dict[str, Any]]:
    """Part (c) rows: every size, dynamics and fire placement, 200 buildings each (5 with ``quick``)."""
    n = 5 if quick else EPISODES
    sizes = (25,) if quick else tuple(MAPS)
    return [row for size in sizes for slip in SLIPS for placement in PLACEMENTS
            for row in run_variant(size, slip, placement, n, workers)]


NOTES = [
    "(c) reward_before: the coach silent; reward_after: the same building and seed with the coach in each "
    "style; improved/worse: episodes whose return beat / fell below silence; trapped: timeouts (the evacuee "
    "never got out); reward_informed: an evacuee that knows every exit and fire, on the same world stream.",
    "(c) 'fires across the route': the generator puts the first fire on a cell every shortest route from the "
    "start to its nearest exit passes through (so the first plan meets a fire); 'uniform': every fire "
    "uniformly at random, as in the thesis.",
    "(c) the simulated evacuee (thesis 3.2.5.1) knows only the exits it found exploring, believes each "
    "update exactly and re-plans optimally; the coach knows which exits it found (an oracle read from the "
    "simulator). These assumptions decide the numbers.",
]


def run(*, quick: bool = False) -> dict[str, Any]:
    """``coachbot bench spear-reward``: part (c) of ``bench spear`` alone."""
    return {"benchmark": "spear-reward", "settings": {"episodes": 5 if quick else EPISODES, "quick": quick},
            "rows": rows(quick=quick), "notes": NOTES}
