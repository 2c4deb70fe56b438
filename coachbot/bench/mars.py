"""``coachbot bench mars``: per-turn planning time and targets found, flat MARS vs H-MARS, 1k-100k states.

At each size both planners play the same generated tasks (:func:`coachbot.search.episode.task_world`:
task ``k`` has its own map, hidden targets and sensor noise, the k-th reading of a square being
the same whichever planner's drone takes it) in the same process, with a fully compliant
simulated human, for :data:`TURNS` turns. A task's count swings by several targets with where the
targets lie, so rows give the mean and standard deviation over the tasks, and H-MARS's rows the
paired comparison with flat MARS on the same tasks (wins / ties / losses, mean and sd of the
difference). :data:`TASKS` sets how many tasks each size plays: many on small maps, fewer on the
large ones, where one flat-MARS task takes a minute or more. A turn's planning time covers every drone
step's planning (4 drones x 3 squares) and the human's recommendation; rows give the median and
longest turn over all tasks, and the longest one-off preparation of a map before its first turn
(``setup_seconds``: H-MARS's METIS partition; 0 for flat MARS). Flat MARS is not run at sizes
after the first one where one of its turns took over :data:`FLAT_LIMIT` seconds (that size's
tasks still play out, so both planners are compared there; a task stops early only if a turn
passes three times the limit).

Targets: every H-MARS turn under 1 s at 100k states; H-MARS finds at least as many
targets as flat MARS (mean over the same tasks) at every size. Both are reported in ``notes`` as
measured, pass or fail.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from coachbot.search.episode import EpisodeResult, EpisodeSettings, run_episode, task_config, task_world
from coachbot.search.hmars import HMARS
from coachbot.search.mars import FlatMARS

SIZES = (1_000, 3_000, 10_000, 30_000, 100_000)
QUICK_SIZES = (1_000, 3_000)
FLAT_LIMIT = 10.0
TURNS = 60
QUICK_TURNS = 5
#: Tasks per size: enough for a paired comparison where a task is cheap, fewer where flat MARS takes minutes.
TASKS = {1_000: 16, 3_000: 12, 10_000: 10, 30_000: 4, 100_000: 2}
QUICK_TASKS = 2
PLANNERS = (("mars", FlatMARS), ("hmars", HMARS))


def _row(name: str, results: list[EpisodeResult]) -> dict[str, Any]:
    found = np.array([r.found for r in results], dtype=float)
    ts = np.concatenate([r.turn_seconds for r in results])
    return {"method": name, "states": int(np.mean([r.states for r in results])), "tasks": len(results),
            "seconds": round(float(np.median(ts)), 5), "max_seconds": round(float(ts.max()), 5),
            "setup_seconds": round(max(r.setup_seconds for r in results), 5),
            "turns": sum(r.steps for r in results), "targets": round(float(np.mean([r.targets for r in results])), 1),
            "found": round(float(found.mean()), 2), "found_sd": round(float(found.std(ddof=1)), 2) if len(found) > 1 else 0.0,
            "found_per_task": " ".join(str(r.found) for r in results)}


def _paired(row: dict[str, Any], mine: list[EpisodeResult], flat: list[EpisodeResult]) -> None:
    """Add the paired comparison with flat MARS on the same tasks to H-MARS's ``row``."""
    d = np.array([a.found - b.found for a, b in zip(mine, flat)], dtype=float)
    row["vs_flat"] = f"{int((d > 0).sum())}/{int((d == 0).sum())}/{int((d < 0).sum())}"
    row["diff"] = round(float(d.mean()), 2)
    row["diff_sd"] = round(float(d.std(ddof=1)), 2) if len(d) > 1 else 0.0


def run(quick: bool = False) -> dict[str, Any]:
    sizes = QUICK_SIZES if quick else SIZES
    settings = EpisodeSettings(steps=QUICK_TURNS if quick else TURNS)
    rows: list[dict[str, Any]] = []
    notes: list[str] = []
    flat_on = True
    ok_time, ok_found = True, True
    for n in sizes:
        tasks = QUICK_TASKS if quick else TASKS[n]
        played: dict[str, list[EpisodeResult]] = {name: [] for name, _ in PLANNERS}
        for k in range(tasks):
            for name, make in PLANNERS:
                if name == "mars" and not flat_on:
                    continue
                world = task_world(n, k, settings)
                played[name].append(run_episode(world, make(task_config(world)), settings, np.random.default_rng(k),
                                                time_limit=3 * FLAT_LIMIT if name == "mars" else None))
        per = {name: _row(name, rs) for name, rs in played.items() if rs}
        if "mars" in per:
            flat, mine = played["mars"], played["hmars"]
            per["hmars"]["speedup"] = round(per["mars"]["seconds"] / max(per["hmars"]["seconds"], 1e-9), 2)
            if per["mars"]["turns"] == per["hmars"]["turns"]:
                _paired(per["hmars"], mine, flat)
                ok_found &= per["hmars"]["found"] >= per["mars"]["found"]
            if per["mars"]["max_seconds"] > FLAT_LIMIT:
                flat_on = False
                notes.append(f"flat MARS passed {FLAT_LIMIT:g} s on a turn at {per['mars']['states']} states; "
                             "not run above.")
        rows.extend(per.values())
        if n == 100_000 and per["hmars"]["max_seconds"] >= 1.0:
            ok_time = False
    if not quick:
        notes.append(f"target: every H-MARS turn < 1 s at 100k states: {'met' if ok_time else 'NOT met'}.")
        notes.append("target: H-MARS finds at least as many targets as flat MARS (mean over the same tasks) at every "
                     f"size flat MARS ran: {'met' if ok_found else 'NOT met'}.")
    notes.append("found = mean (found_sd = sd) targets found over `tasks` seeded tasks per size, the same tasks and "
                 "sensor noise for both planners; vs_flat = H-MARS's wins/ties/losses against flat MARS task by task, "
                 "diff = mean (diff_sd = sd) of H-MARS minus flat; seconds = median planning time per turn (4 drones "
                 "x 3 steps re-solved, plus the recommendation); setup_seconds = the longest one-off partition of a map before "
                 "its first turn; speedup = flat median / H-MARS median.")
    return {"benchmark": "mars",
            "settings": {"turns": settings.steps, "tasks": QUICK_TASKS if quick else dict(TASKS),
                         "drones": settings.drones, "speed": settings.speed, "density": settings.density,
                         "fp": settings.fp, "fn": settings.fn, "quick": quick},
            "rows": rows, "notes": notes}
