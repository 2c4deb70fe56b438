"""Evaluate many session logs: read each once, compute its measures, on a local process pool or a Dask cluster.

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


def _task(args: tuple) -> dict[str, Any]:
    """``(path, with_domain[, source])``: ``source`` is the log's bytes (shipped to a cluster worker) or
    the path this worker reads it by (``--shared-fs``); ``path`` is what the results call it."""
    path, with_domain, *source = args
    if not source:
        try:
            return evaluate_log(path, with_domain=with_domain)
        except LogError as exc:
            return {"path": path, "failed": str(exc)}
        except Exception as exc:  # a damaged log (bad metadata, events missing fields) is listed, never fatal
            return {"path": path, "failed": f"{path}: cannot evaluate this log ({type(exc).__name__}: {exc})"}
    import tempfile

    data = source[0]
    with tempfile.TemporaryDirectory(prefix="coachbot-eval-") as tmp:
        where = data
        if isinstance(data, bytes):
            where = str(Path(tmp) / Path(path).name)
            Path(where).write_bytes(data)
        try:
            out = evaluate_log(where, with_domain=with_domain)
        except LogError as exc:
            return {"path": path, "failed": str(exc).replace(str(where), path)}
        except Exception as exc:  # as above, on a cluster worker
            return {"path": path, "failed": f"{path}: cannot evaluate this log ({type(exc).__name__}: {exc})"}
    out["path"] = path
    return out


def _ship(task: tuple[str, bool]) -> tuple:
    """Before a task goes to a cluster worker: the log's bytes travel with it (no shared filesystem)."""
    path, with_domain = task
    try:
        data = Path(path).read_bytes()
    except OSError:
        return task  # the worker reports it the way a local run does
    return (path, with_domain, data)


def _shared(task: tuple[str, bool]) -> tuple:
    """``--shared-fs``: the worker reads the log itself, by its absolute path."""
    return (task[0], task[1], str(Path(task[0]).resolve()))


def evaluate_logs(paths: list[str | Path], *, workers: int | None = None,
                  with_domain: bool = False) -> dict[str, Any]:
    """Evaluate logs (in a process pool when there are many) and pool them per scenario x condition.

    Args:
        paths: Log files, evaluated in this order (results keep it whatever the worker count).
        workers: Local worker processes (default: all cores; 1 runs in this process); with a cluster
            (:mod:`coachbot.pool`) the logs go to its workers as bytes.
        with_domain: Keep each log's attached domain file (for the SVG/HTML report).

    Returns:
        ``{"sessions": [...], "pooled": [...], "truncated": N, "errors": [{"path", "error"}]}``.
    """
    tasks = [(str(p), with_domain) for p in paths]
    workers = workers or os.cpu_count() or 1
    from coachbot import pool as executors

    # On a cluster the logs travel as bytes, read here chunk by chunk as they are sent (or, with
    # --shared-fs, by their absolute paths); locally the workers read them.
    prepare = None if not executors.remote() else _shared if executors.shared_fs() else _ship
    results = executors.pool_map(_task, tasks, workers, chunksize=max(1, len(tasks) // (workers * 8)),
                            serial_below=POOL_MIN, label="eval: logs", prepare=prepare)
    sessions = [r for r in results if "failed" not in r]
    errors = [{"path": r["path"], "error": r["failed"]} for r in results if "failed" in r]
    return {"sessions": sessions, "pooled": pool(sessions),
            "truncated": sum(1 for s in sessions if s["truncated"]), "errors": errors}
