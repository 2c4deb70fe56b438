"""``coachbot bench scale``: the same study games on 1 and 2 local workers and on Dask (2 workers, loopback).

The workload is ``study rare``'s: every participant plays the colour Sudoku in the three conditions
through the real session, each game written as an MCAP log (``--logs``). Three ways run side by side
in this process on the same tasks and seeds:

- the baseline, one worker: the games one after another in this process;
- the local process pool with 2 workers (the workers write the logs into the folder);
- a ``distributed.LocalCluster`` of 2 worker processes (one thread each) on 127.0.0.1, reached
  through ``--cluster``'s code path: tasks, the code version and the domain files travel to the
  workers, results and the logs' bytes come back and the client writes the logs.

Each row gives sessions per second, the speed-up over the baseline, the peak RSS of the busiest
process (worker or, for the baseline, this process), and the per-session cost: wall-clock
core-seconds (wall time x workers / sessions) and the seconds spent inside the game. The notes say
what dominates a session on Dask: the simulation (seconds in the task), pickling (a measured
round trip of one task and its result) or log transfer (a measured pickle round trip of the log's
bytes and writing it under ``--logs``). Every way must give the same rows (checked).
"""

from __future__ import annotations

import pickle
import tempfile
import time
from pathlib import Path


def _way(label: str, participants: int, seed: int, workers: int, logs: Path, cluster: str | None) -> dict:
    from coachbot import pool
    from coachbot.scenarios.rare_games.study import run_games, summarise

    logs.mkdir(parents=True)
    t = time.perf_counter()
    results = run_games(participants, seed, workers, str(logs)) if cluster is None else \
        _on(cluster, lambda: run_games(participants, seed, workers, str(logs)))
    wall = time.perf_counter() - t
    run = pool.last_run()
    n = len(results)
    return {"label": label, "wall": wall, "sessions": n, "workers": workers, "run": run, "rows": summarise(results),
            "results": results, "logs": sorted(logs.glob("*.mcap"))}


def _on(cluster: str, fn):
    from coachbot import pool

    pool.configure(cluster=cluster)
    try:
        return fn()
    finally:
        pool.configure()


def _roundtrip(obj, repeats: int = 5) -> float:
    """Seconds to pickle and unpickle ``obj`` once (best of ``repeats``)."""
    best = float("inf")
    for _ in range(repeats):
        t = time.perf_counter()
        pickle.loads(pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL))
        best = min(best, time.perf_counter() - t)
    return best


def run(quick: bool = False) -> dict:
    from distributed import LocalCluster

    from coachbot import pool
    from coachbot.scenarios.rare_games.study import BOARDS, CONDITIONS, run_games

    participants = 2 if quick else 16
    seed = 0
    with tempfile.TemporaryDirectory(prefix="coachbot-bench-scale-") as tmp:
        root = Path(tmp)
        ways = [_way("local, 1 worker (baseline)", participants, seed, 1, root / "one", None),
                _way("local pool, 2 workers", participants, seed, 2, root / "two", None)]
        started = time.perf_counter()
        with LocalCluster(processes=True, n_workers=2, threads_per_worker=1, host="127.0.0.1",
                          dashboard_address="127.0.0.1:0") as cluster:
            cluster_seconds = time.perf_counter() - started
            address = cluster.scheduler_address
            # a warm-up so that the workers' first imports are not counted: a fresh worker pays them once
            _on(address, lambda: run_games(1, seed + 1, 2, None))
            ways.append(_way("dask, 2 workers (loopback)", participants, seed, 2, root / "dask", address))
            pool.close_clients()
        dask = ways[-1]
        # What a session costs on Dask besides the game: pickling its task and result, moving its log.
        task = (0, CONDITIONS[0], BOARDS[0], seed * 1_000_003, str(root / "dask"))
        pickling = _roundtrip(task) + sum(_roundtrip(r) for r in dask["results"]) / dask["sessions"]
        logs = [p.read_bytes() for p in dask["logs"]]
        t = time.perf_counter()
        for i, data in enumerate(logs):
            pickle.loads(pickle.dumps(data, protocol=pickle.HIGHEST_PROTOCOL))
            (root / f"write-{i}.mcap").write_bytes(data)
        log_transfer = (time.perf_counter() - t) / max(1, len(logs))
        log_kb = sum(len(b) for b in logs) / max(1, len(logs)) / 1024
    base = ways[0]
    rows = []
    for w in ways:
        peak = max(w["run"]["peak_kb"].values() or [0])
        rows.append({"method": w["label"], "sessions": w["sessions"], "seconds": round(w["wall"], 3),
                     "sessions_per_second": round(w["sessions"] / w["wall"], 2),
                     "speedup": round(base["wall"] / w["wall"], 2), "peak_rss_mb": round(peak / 1024, 1),
                     "core_seconds_per_session": round(w["wall"] * w["workers"] / w["sessions"], 4),
                     "game_seconds_per_session": round(w["run"]["task_seconds"] / w["sessions"], 4)})
    same = all(w["rows"] == base["rows"] for w in ways)
    game = dask["run"]["task_seconds"] / dask["sessions"]
    costs = {"simulation": game, "pickling": pickling, "log transfer": log_transfer}
    # the rest of a Dask session's core-seconds: the scheduler's round trips, moving chunks, the client's writes
    dispatch = max(0.0, rows[-1]["core_seconds_per_session"] - game)
    dominant = max(costs, key=costs.get)
    per_session = rows[-1]["core_seconds_per_session"]
    estimate = {m: round(1_000_000 * per_session / (m * 2) / 3600, 2) for m in (10, 100)}
    return {"benchmark": "scale",
            "settings": {"participants": participants, "sessions": base["sessions"], "seed": seed, "logs": "on",
                         "cluster": "LocalCluster 2 processes x 1 thread, 127.0.0.1"},
            "rows": rows,
            "per_session": {k: round(v, 6) for k, v in costs.items()} | {"log_kb": round(log_kb, 1),
                                                                          "dispatch": round(dispatch, 6)},
            "dominates": dominant, "identical_rows": same,
            "estimate_hours_1m_sessions": {f"{m} machines x 2 workers": h for m, h in estimate.items()},
            "notes": [f"rows identical in all three ways: {same}",
                      f"per session on Dask: simulation {game * 1e3:.1f} ms, pickling task+result "
                      f"{pickling * 1e3:.3f} ms, log transfer {log_transfer * 1e3:.3f} ms ({log_kb:.0f} KiB "
                      f"a log); {dominant} dominates. The rest of a core-second per session, dispatch "
                      f"(scheduler round trips, chunks in flight, the client writing logs): {dispatch * 1e3:.1f} ms",
                      f"starting the cluster took {cluster_seconds:.1f} s (not counted; one warm-up game per "
                      "worker was played first, so the workers' imports are not counted either)",
                      "1,000,000 sessions at the Dask row's core-seconds per session, 2 workers a machine: "
                      + ", ".join(f"{m} machines {h} h" for m, h in estimate.items())
                      + " (compute only; docs/scale.md)",
                      "peak RSS: the busiest process (a worker, or this process for the baseline)."]}
