"""``coachbot bench eval``: evaluating 1,000 session logs, on the process pool vs one process.

Real logs are recorded first (every scenario, a few seeds each, through SessionRunner with
random ticks and questions); they are then copied to make up the count, so every file is a real
log that is read and evaluated in full. Both ways run side by side in this process on the same
files: the baseline evaluates them one after another in this process (``workers=1``), the
measured run uses :func:`coachbot.evaluate.logs.evaluate_logs` with all cores. The goal is
1,000 logs in under a minute.
"""

from __future__ import annotations

import os
import shutil
import tempfile
import time
from pathlib import Path

UNIQUE_PER_SCENARIO = 4


def _record(folder: Path) -> list[Path]:
    import numpy as np

    from coachbot.registry import SCENARIOS, open_scenario
    from coachbot.session.runner import SessionRunner
    from coachbot.session.turns import UserTurn

    paths = []
    for sid in SCENARIOS:
        for k in range(UNIQUE_PER_SCENARIO):
            rng = np.random.default_rng([7, k])
            path = folder / f"{sid}-{k}.mcap"
            with SessionRunner(open_scenario(sid, seed=k), path) as runner:
                runner.start()
                for _ in range(80):
                    if runner.finished:
                        break
                    runner.step(UserTurn.say("why?") if rng.random() < 0.2 else UserTurn.tick())
            paths.append(path)
    return paths


def run(quick: bool = False) -> dict:
    from coachbot.evaluate.logs import evaluate_logs

    n = 60 if quick else 1000
    workers = os.cpu_count() or 1
    with tempfile.TemporaryDirectory(prefix="coachbot-bench-eval-") as tmp:
        folder = Path(tmp)
        unique = _record(folder)
        logs = []
        for i in range(n):
            src = unique[i % len(unique)]
            dst = folder / f"copy-{i:05d}-{src.name}"
            shutil.copyfile(src, dst)
            logs.append(dst)
        size = sum(p.stat().st_size for p in logs)
        t = time.perf_counter()
        base = evaluate_logs(logs, workers=1)
        serial = time.perf_counter() - t
        t = time.perf_counter()
        fast = evaluate_logs(logs, workers=workers)
        pooled = time.perf_counter() - t
    same = base["pooled"] == fast["pooled"]
    rows = [
        {"method": "one process (baseline)", "logs": n, "seconds": round(serial, 3),
         "logs_per_second": round(n / serial, 1), "speedup": 1.0},
        {"method": f"process pool ({workers} workers)", "logs": n, "seconds": round(pooled, 3),
         "logs_per_second": round(n / pooled, 1), "speedup": round(serial / pooled, 2)},
    ]
    return {"benchmark": "eval", "settings": {"logs": n, "unique_logs": len(unique), "megabytes": round(size / 1e6, 1),
                                              "workers": workers},
            "rows": rows,
            "notes": [f"pooled results identical to the baseline: {same}",
                      "goal: 1,000 logs in under 60 s on this machine."]}
