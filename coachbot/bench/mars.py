"""``coachbot bench mars``: per-turn planning time of flat MARS and H-MARS, side by side, 1k-100k states.

At each size both planners play the same generated task (:mod:`coachbot.search.episode`: same
map, same hidden targets, same sensor seed) in the same process, with a fully compliant
simulated human, for a fixed number of turns. A turn's planning time covers every drone step's
planning (4 drones x 3 squares) and the human's recommendation. Rows give the median and the
longest turn and the targets found. Flat MARS is not run at sizes after the first one where one
of its turns took over :data:`FLAT_LIMIT` seconds.

Targets (issue 6): every H-MARS turn under 1 s at 100k states; H-MARS finds at least as many
targets as flat MARS at every size. Both are reported in ``notes`` as measured, pass or fail.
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


def run(quick: bool = False) -> dict[str, Any]:
    sizes = QUICK_SIZES if quick else SIZES
    turns = QUICK_TURNS if quick else TURNS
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
            world = generated_world(n, np.random.default_rng([0, n]), settings)
            planner = make(task_config(world))
            r = run_episode(world, planner, settings, np.random.default_rng([1, n]),
                            time_limit=FLAT_LIMIT if name == "mars" else None)
            ts = np.asarray(r.turn_seconds)
            row = {"method": name, "states": r.states, "seconds": round(float(np.median(ts)), 5),
                   "max_seconds": round(float(ts.max()), 5), "turns": r.steps, "targets": r.targets, "found": r.found}
            per[name] = row
            rows.append(row)
            if name == "mars" and ts.max() > FLAT_LIMIT:
                flat_on = False
                notes.append(f"flat MARS passed {FLAT_LIMIT:g} s on a turn at {r.states} states; not run above.")
        if "mars" in per:
            per["hmars"]["speedup"] = round(per["mars"]["seconds"] / max(per["hmars"]["seconds"], 1e-9), 2)
            if per["mars"]["turns"] == per["hmars"]["turns"] and per["hmars"]["found"] < per["mars"]["found"]:
                ok_found = False
        if n == 100_000 and per["hmars"]["max_seconds"] >= 1.0:
            ok_time = False
    if not quick:
        notes.append(f"target: every H-MARS turn < 1 s at 100k states: {'met' if ok_time else 'NOT met'}.")
        notes.append(f"target: H-MARS finds at least as many targets as flat MARS at every size: "
                     f"{'met' if ok_found else 'NOT met'}.")
    notes.append("seconds = median planning time per turn (4 drones x 3 steps re-solved, plus the recommendation); "
                 "speedup = flat median / H-MARS median.")
    return {"benchmark": "mars",
            "settings": {"turns": turns, "drones": settings.drones, "speed": settings.speed,
                         "density": settings.density, "fp": settings.fp, "fn": settings.fn, "quick": quick},
            "rows": rows, "notes": notes}
