"""A local process pool that shows progress and stops cleanly on Ctrl-C.

:func:`pool_map` is ``list(map(fn, tasks))`` on ``workers`` processes, results in task order. The
workers ignore SIGINT (Ctrl-C reaches the whole process group; only the parent acts on it). When
the parent is interrupted it cancels the pending tasks, ends the workers (SIGTERM, then SIGKILL
for any still there after a second) and re-raises :class:`KeyboardInterrupt`, which the CLI turns
into exit status 130. Nothing waits for a running task to finish.

Files a task writes should go through :func:`part_path` / :func:`finish_part`: written under a
``.part`` name and renamed when whole, so an interrupted run leaves whole files and ``.part``
leftovers, which :func:`remove_parts` deletes.
"""

from __future__ import annotations

import os
import signal
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Any, TypeVar

from coachbot import progress

T = TypeVar("T")
PART = ".part"
#: How long ended workers get to exit on SIGTERM before they are killed.
TERM_GRACE = 1.0


def _ignore_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _end_workers(pool) -> None:
    """Cancel what has not started and end every worker now (never waits for a running task)."""
    import time

    procs = list((getattr(pool, "_processes", None) or {}).values())  # the executor has no public handle
    pool.shutdown(wait=False, cancel_futures=True)
    for p in procs:
        if p.is_alive():
            p.terminate()
    deadline = time.monotonic() + TERM_GRACE
    for p in procs:
        p.join(max(0.0, deadline - time.monotonic()))
    for p in procs:
        if p.is_alive():
            p.kill()
            p.join(1.0)


def pool_map(fn: Callable[[Any], T], tasks: Sequence[Any], workers: int | None = None, *,
             chunksize: int = 1, label: str = "", serial_below: int = 2) -> list[T]:
    """``[fn(t) for t in tasks]`` on a process pool (in this process when ``workers`` <= 1 or few tasks).

    Args:
        fn: A module-level function (it is pickled to the workers).
        tasks: Its arguments, one per call.
        workers: Worker processes (default: all cores).
        chunksize: Tasks sent to a worker at a time.
        label: What the progress bar says (:mod:`coachbot.progress`; drawn only on a terminal).
        serial_below: Fewer tasks than this run in this process.

    Raises:
        KeyboardInterrupt: Interrupted; the workers are gone and no task is pending.
    """
    workers = workers or os.cpu_count() or 1
    tasks = list(tasks)
    with progress.task(label or "working", total=len(tasks)) as advance:
        if workers <= 1 or len(tasks) < serial_below:
            out = []
            for t in tasks:
                out.append(fn(t))
                advance(1)
            return out
        from concurrent.futures import ProcessPoolExecutor

        pool = ProcessPoolExecutor(max_workers=min(workers, len(tasks)), initializer=_ignore_sigint)
        try:
            results = []
            for r in pool.map(fn, tasks, chunksize=max(1, chunksize)):
                results.append(r)
                advance(1)
        except BaseException:
            previous = signal.signal(signal.SIGINT, signal.SIG_IGN)  # a second Ctrl-C must not stop the clean-up
            try:
                _end_workers(pool)
            finally:
                signal.signal(signal.SIGINT, previous)
            raise
        pool.shutdown(wait=True)
        return results


def part_path(path: str | Path) -> Path:
    """Where a file is written until it is whole: ``run.mcap`` -> ``run.mcap.part``."""
    path = Path(path)
    return path.with_name(path.name + PART)


def finish_part(path: str | Path) -> Path:
    """Rename the whole ``part_path(path)`` to ``path``; returns ``path``."""
    path = Path(path)
    os.replace(part_path(path), path)
    return path


def remove_parts(folder: str | Path | None, pattern: str = "*") -> list[Path]:
    """Delete the half-written ``<pattern>.part`` files in ``folder``; returns what was removed."""
    if folder is None or not Path(folder).is_dir():
        return []
    removed = sorted(Path(folder).glob(pattern + PART))
    for p in removed:
        p.unlink(missing_ok=True)
    return removed


def iterate(items: Iterable[T], label: str, total: int | None = None) -> Iterable[T]:
    """``items``, advancing a progress bar (for serial loops: ``eval parsec``)."""
    with progress.task(label, total=total) as advance:
        for item in items:
            yield item
            advance(1)
