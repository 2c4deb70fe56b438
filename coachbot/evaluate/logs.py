"""Evaluate many session logs: read each once, compute its measures, on a local process pool.

A log that is truncated or corrupt part-way still counts: its events up to the break are
evaluated and the session is marked ``truncated`` with the reader's reason. Only a file that is
not an MCAP log at all (missing, empty, bad magic) becomes an entry of ``errors``; nothing here
raises for a bad log.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from coachbot.errors import LogError
from coachbot.evaluate.metrics import pool, session_metrics
from coachbot.session.reader import read_log

#: Below this many logs a pool costs more to start than it saves.
POOL_MIN = 64


def evaluate_log(path: str | Path, *, with_domain: bool = False) -> dict[str, Any]:
    """Read one log and return its measures (see :func:`coachbot.evaluate.metrics.session_metrics`).

    Args:
        path: The ``.mcap`` file.
        with_domain: Also return the attached ``domain.toml`` text (under ``"domain_toml"``), for reports.

    Returns:
        The session's measures plus ``path``, ``complete``, ``truncated`` and ``error``.

    Raises:
        LogError: Not an MCAP file (missing, empty, bad magic).
    """
    log = read_log(path)
    meta = log.metadata.get("coachbot", {})
    out = session_metrics(meta, log.events)
    out.update(path=str(path), complete=log.complete, truncated=not log.complete, error=log.error)
    if with_domain:
        raw = log.attachments.get("domain.toml")
        out["domain_toml"] = raw.decode("utf-8", "replace") if raw is not None else None
    return out


def _task(args: tuple[str, bool]) -> dict[str, Any]:
    path, with_domain = args
    try:
        return evaluate_log(path, with_domain=with_domain)
    except LogError as exc:
        return {"path": path, "failed": str(exc)}
    except Exception as exc:  # a damaged log (bad metadata, events missing fields) is listed, never fatal
        return {"path": path, "failed": f"{path}: cannot evaluate this log ({type(exc).__name__}: {exc})"}


def evaluate_logs(paths: list[str | Path], *, workers: int | None = None,
                  with_domain: bool = False) -> dict[str, Any]:
    """Evaluate logs (in a process pool when there are many) and pool them per scenario x condition.

    Args:
        paths: Log files, evaluated in this order (results keep it whatever the worker count).
        workers: Worker processes (default: all cores; 1 runs in this process).
        with_domain: Keep each log's attached domain file (for the SVG/HTML report).

    Returns:
        ``{"sessions": [...], "pooled": [...], "truncated": N, "errors": [{"path", "error"}]}``.
    """
    tasks = [(str(p), with_domain) for p in paths]
    workers = workers or os.cpu_count() or 1
    from coachbot.pool import pool_map

    results = pool_map(_task, tasks, workers, chunksize=max(1, len(tasks) // (workers * 8)), serial_below=POOL_MIN,
                       label="eval: logs")
    sessions = [r for r in results if "failed" not in r]
    errors = [{"path": r["path"], "error": r["failed"]} for r in results if "failed" in r]
    return {"sessions": sessions, "pooled": pool(sessions),
            "truncated": sum(1 for s in sessions if s["truncated"]), "errors": errors}
