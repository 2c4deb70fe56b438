"""``coachbot bench mars``: per-turn planning time of flat MARS and H-MARS, side by side, 1k-100k states.

At each size both planners play the same :data:`TASKS` generated tasks (:mod:`coachbot.search.episode`:
task ``k`` has its own map, hidden targets and sensor seed, the same for both planners) in the same
process, with a fully compliant simulated human, for a fixed number of turns. One task per size is
too noisy to compare targets found (a task's count swings by several targets with where the
targets happen to lie), so rows give the mean targets found over the tasks, with each task's count,
and the median and longest turn over all of them. A turn's planning time covers every drone
step's planning (4 drones x 3 squares) and the human's recommendation. Flat MARS is not run at
sizes after the first one where one of its turns took over :data:`FLAT_LIMIT` seconds.

Targets (issue 6): every H-MARS turn under 1 s at 100k states; H-MARS finds at least as many
targets as flat MARS (mean over the tasks) at every size. Both are reported in ``notes`` as
measured, pass or fail.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from coachbot.search.episode import EpisodeSettings, generated_world, run_episode, task_config
from coachbot.search.hmars import HMARS
from coachbot.search.mars import FlatMARS

SIZES = (1_000, 3_000, 10_000, 30_000, 100_000)
QUICK_SIZES = (1_000, 3_000)
FLAT_LIMIT = 10.0
TURNS = 60
QUICK_TURNS = 5
TASKS = 5
QUICK_TASKS = 2


def _play(make, n: int, tasks: int, settings: EpisodeSettings, limit: float | None) -> dict[str, Any]:
    """Play ``tasks`` seeded tasks of size ``n`` with planners from ``make``; aggregate as one row."""
    found, turns, targets, states, seconds = [], 0, [], [], []
    for k in range(tasks):
        world = generated_world(n, np.random.default_rng([0, n, k]), settings)
        r = run_episode(world, make(task_config(world)), settings, np.random.default_rng([1, n, k]), time_limit=limit)
        found.append(r.found)
        targets.append(r.targets)
        states.append(r.states)
        turns += r.steps
        seconds.extend(r.turn_seconds)
    ts = np.asarray(seconds)
    return {"states": int(np.mean(states)), "tasks": tasks, "seconds": round(float(np.median(ts)), 5),
            "max_seconds": round(float(ts.max()), 5), "turns": turns, "targets": round(float(np.mean(targets)), 1),
            "found": round(float(np.mean(found)), 2), "found_per_task": " ".join(map(str, found))}


def run(quick: bool = False) -> dict[str, Any]:
    sizes = QUICK_SIZES if quick else SIZES
    turns = QUICK_TURNS if quick else TURNS
    tasks = QUICK_TASKS if quick else TASKS
    settings = EpisodeSettings(steps=turns)
    rows: list[dict[str, Any]] = []
    notes: list[str] = []
    flat_on = True
    ok_time, ok_found = True, True
    for n in sizes:
        per: dict[str, dict[str, Any]] = {}
        for name, make in (("mars", FlatMARS), ("hmars", HMARS)):
            if name == "mars" and not flat_on:
                continue
            row = {"method": name, **_play(make, n, tasks, settings, FLAT_LIMIT if name == "mars" else None)}
            per[name] = row
            rows.append(row)
            if name == "mars" and row["max_seconds"] > FLAT_LIMIT:
                flat_on = False
                notes.append(f"flat MARS passed {FLAT_LIMIT:g} s on a turn at {row['states']} states; not run above.")
        if "mars" in per:
            per["hmars"]["speedup"] = round(per["mars"]["seconds"] / max(per["hmars"]["seconds"], 1e-9), 2)
            if per["mars"]["turns"] == per["hmars"]["turns"] and per["hmars"]["found"] < per["mars"]["found"]:
                ok_found = False
        if n == 100_000 and per["hmars"]["max_seconds"] >= 1.0:
            ok_time = False
    if not quick:
        notes.append(f"target: every H-MARS turn < 1 s at 100k states: {'met' if ok_time else 'NOT met'}.")
        notes.append(f"target: H-MARS finds at least as many targets as flat MARS (mean of {tasks} tasks) at every "
                     f"size: {'met' if ok_found else 'NOT met'}.")
    notes.append(f"found = mean targets found over {tasks} seeded tasks per size (the same tasks for both planners), "
                 "found_per_task = each task's count; seconds = median planning time per turn over all of them "
                 "(4 drones x 3 steps re-solved, plus the recommendation); speedup = flat median / H-MARS median.")
    return {"benchmark": "mars",
            "settings": {"turns": turns, "tasks": tasks, "drones": settings.drones, "speed": settings.speed,
                         "density": settings.density, "fp": settings.fp, "fn": settings.fn, "quick": quick},
            "rows": rows, "notes": notes}
