"""One executor seam for every parallel site: a local process pool, or a Dask cluster.

:func:`pool_map` is ``list(map(fn, tasks))``, results in task order, on a
:class:`concurrent.futures.Executor`: by default a local :class:`~concurrent.futures.ProcessPoolExecutor`
on ``workers`` processes; with a cluster (``--cluster tcp://HOST:PORT``, :func:`configure`, or
``$COACHBOT_CLUSTER``) the executor of a ``distributed.Client`` connected to that Dask scheduler
(``dask``/``distributed`` are imported only then). Tasks travel in chunks; progress
(:mod:`coachbot.progress`) follows the chunks as they complete, and only a bounded number of
chunks is in flight at a time.

Ctrl-C: the local workers ignore SIGINT (Ctrl-C reaches the whole process group; only the parent
acts on it). When the parent is interrupted it cancels the pending tasks (on a cluster: every
future it submitted), ends the local workers (SIGTERM, then SIGKILL for any still there after a
second) and re-raises :class:`KeyboardInterrupt`, which the CLI turns into exit status 130.
Nothing waits for a running task to finish.

On a cluster nothing assumes a shared filesystem (docs/scale.md): every chunk carries the client's
code version, checked on the worker, and the client's domain files (materialised once per worker
process and used through ``$COACHBOT_DOMAINS``); a task writes its session log through
:func:`log_path`, which on a remote worker is a worker-local folder whose files come back as bytes
with the results; the client writes them under the study's ``--logs`` folder. With ``shared_fs``
the workers write there themselves (by its absolute path).

Files a task writes should go through :func:`part_path` / :func:`finish_part`: written under a
``.part`` name and renamed when whole, so an interrupted run leaves whole files and ``.part``
leftovers, which :func:`remove_parts` deletes.
"""

from __future__ import annotations

import os
import signal
from collections.abc import Callable, Iterable, Sequence
from functools import lru_cache
from pathlib import Path
from typing import Any, TypeVar

from coachbot import progress

T = TypeVar("T")
PART = ".part"
#: How long ended workers get to exit on SIGTERM before they are killed.
TERM_GRACE = 1.0


#: How local worker processes start (see pool_map): "forkserver" keeps them free of this process's state.
START_METHOD = "forkserver"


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


#: The environment variable naming the Dask scheduler when ``--cluster`` is not given.
CLUSTER_ENV = "COACHBOT_CLUSTER"
#: How long connecting to a scheduler may take.
CONNECT_TIMEOUT = "10s"
_settings: dict[str, Any] = {"cluster": None, "shared_fs": False}
_clients: dict[str, Any] = {}
#: What the last :func:`pool_map` did (for ``coachbot bench scale``): see :func:`last_run`.
_last: dict[str, Any] = {}


def configure(*, cluster: str | None = None, shared_fs: bool = False) -> None:
    """The CLI's ``--cluster`` and ``--shared-fs`` for this process (None: ``$COACHBOT_CLUSTER``, else local)."""
    _settings.update(cluster=cluster or None, shared_fs=bool(shared_fs))


def cluster_address(cluster: str | None = None) -> str | None:
    """The scheduler to use: ``cluster``, else :func:`configure`'s, else ``$COACHBOT_CLUSTER``; None: local."""
    address = cluster or _settings["cluster"] or os.environ.get(CLUSTER_ENV) or None
    if address is not None and "://" not in address:
        from coachbot.errors import CoachbotError

        raise CoachbotError(f"--cluster {address}: expected a scheduler address like tcp://HOST:PORT "
                            f"(from --cluster or ${CLUSTER_ENV})")
    return address


def shared_fs() -> bool:
    """Whether the cluster's workers see the client's files at the same absolute paths (``--shared-fs``)."""
    return bool(_settings["shared_fs"])


def remote(cluster: str | None = None) -> bool:
    """Whether tasks go to a Dask cluster (and so may not see this machine's files)."""
    return cluster_address(cluster) is not None


def client(address: str):
    """A ``distributed.Client`` connected to ``address`` (one per address and process, kept open)."""
    from coachbot.errors import CoachbotError

    try:
        from distributed import Client
    except ImportError:
        raise CoachbotError("--cluster needs dask.distributed: pip install 'dask[distributed]'") from None
    c = _clients.get(address)
    if c is not None and c.status == "running":
        return c
    try:
        c = Client(address, timeout=CONNECT_TIMEOUT, set_as_default=False)
    except (OSError, TimeoutError) as exc:
        raise CoachbotError(f"--cluster {address}: no Dask scheduler answers there ({exc}); start one with "
                            "`dask scheduler` and workers with `dask worker ADDRESS` (docs/scale.md)") from None
    try:
        c.wait_for_workers(1, timeout=CONNECT_TIMEOUT)
    except (OSError, TimeoutError):
        c.close()
        raise CoachbotError(f"--cluster {address}: the scheduler has no workers; start some with "
                            f"`dask worker {address}` (docs/scale.md)") from None
    _clients[address] = c
    return c


def close_clients() -> None:
    """Close the clients :func:`client` opened (tests; a CLI run just exits)."""
    while _clients:
        _, c = _clients.popitem()
        c.close()


def last_run() -> dict[str, Any]:
    """What the last :func:`pool_map` in this process did: where, tasks, chunks, wall and in-task seconds,
    bytes of the logs that came back, and each worker's peak RSS (KiB) by ``host:pid``."""
    return dict(_last)


# --------------------------------------------------------------------------- what travels
class WorkerMismatch(RuntimeError):
    """A worker runs other coachbot code than the client (raised on the worker, re-raised on the client)."""


@lru_cache(maxsize=1)
def code_version() -> str:
    """``<version>+<sha256 of coachbot's .py files>``: the code a task's rows depend on."""
    import hashlib

    from coachbot import __version__

    root = Path(__file__).resolve().parent
    h = hashlib.sha256()
    for f in sorted(root.rglob("*.py")):
        h.update(str(f.relative_to(root)).encode())
        h.update(f.read_bytes())
    return f"{__version__}+{h.hexdigest()[:16]}"


def _domains_bundle() -> tuple[str, dict[str, bytes]]:
    """The client's domain files (``$COACHBOT_DOMAINS`` or the shipped ones) and their hash."""
    import hashlib

    from coachbot.paths import domains_dir

    root = domains_dir()
    files = {str(f.relative_to(root)): f.read_bytes() for f in sorted(root.rglob("*")) if f.is_file()} \
        if root.is_dir() else {}
    h = hashlib.sha256()
    for name, data in files.items():
        h.update(name.encode() + b"\0" + data)
    return h.hexdigest()[:16], files


def _remote_context(logs: str | Path | None) -> dict[str, Any]:
    digest, files = _domains_bundle()
    if logs is None:
        how = None
    elif shared_fs():
        how = str(Path(logs).resolve())
    else:
        how = "ship"
    return {"code": code_version(), "domains": (digest, files), "logs": how}


_worker: dict[str, Any] = {"domains": None, "log_home": None, "ship": None}


def _enter(context: dict[str, Any]) -> None:
    """On a worker: check the code version, use the client's domains, and say where logs go."""
    import socket
    import tempfile

    mine = code_version()
    if context["code"] != mine:
        raise WorkerMismatch(f"worker {socket.gethostname()} (pid {os.getpid()}) runs coachbot {mine}, the client "
                             f"{context['code']}: install the same coachbot on every worker (docs/scale.md)")
    digest, files = context["domains"]
    if files and _worker["domains"] != digest:
        from coachbot.paths import DOMAINS_ENV

        folder = Path(tempfile.gettempdir()) / f"coachbot-domains-{digest}-{os.getpid()}"
        for name, data in files.items():
            target = folder / name
            target.parent.mkdir(parents=True, exist_ok=True)
            target.write_bytes(data)
        os.environ[DOMAINS_ENV] = str(folder)
        _worker["domains"] = digest
    how = context["logs"]
    if how == "ship":
        if _worker["ship"] is None:
            _worker["ship"] = Path(tempfile.mkdtemp(prefix="coachbot-logs-"))
        _worker["log_home"] = _worker["ship"]
    else:
        _worker["log_home"] = Path(how) if how else None


def log_path(folder: str | Path, name: str) -> Path:
    """Where a task writes the log ``name`` meant for ``folder`` (the study's ``--logs``).

    Locally that is ``folder/name``; on a cluster worker a worker-local folder whose files go back to
    the client with the results (or, with ``--shared-fs``, the client's folder by its absolute path).
    """
    home = _worker["log_home"]
    return Path(home if home is not None else folder) / name


def _collect_logs() -> list[tuple[str, bytes]]:
    """The whole logs a task left in the worker-local folder, as bytes (the folder is emptied)."""
    home = _worker["ship"]
    if home is None or _worker["log_home"] != home:
        return []
    out = []
    for f in sorted(home.iterdir()):
        if not f.name.endswith(PART):
            out.append((f.name, f.read_bytes()))
        f.unlink(missing_ok=True)
    return out


def _run_chunk(fn: Callable[[Any], T], chunk: list, context: dict[str, Any] | None) -> dict[str, Any]:
    """Run ``fn`` on each task of ``chunk`` in a worker: results, the logs made, in-task seconds, peak RSS."""
    import resource
    import time

    start = time.perf_counter()
    if context is not None:
        _enter(context)
    results, logs = [], []
    for task in chunk:
        results.append(fn(task))
        if context is not None:
            logs += _collect_logs()
    return {"results": results, "logs": logs, "seconds": time.perf_counter() - start,
            "worker": f"{os.uname().nodename}:{os.getpid()}",
            "peak_kb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss}


# --------------------------------------------------------------------------- the map
def pool_map(fn: Callable[[Any], T], tasks: Sequence[Any], workers: int | None = None, *,
             chunksize: int = 1, label: str = "", serial_below: int = 2, cluster: str | None = None,
             logs: str | Path | None = None, prepare: Callable[[Any], Any] | None = None) -> list[T]:
    """``[fn(t) for t in tasks]`` on the executor (in this process when local and ``workers`` <= 1 or few tasks).

    Args:
        fn: A module-level function (it is pickled to the workers, by reference).
        tasks: Its arguments, one per call.
        workers: Local worker processes (default: all cores); a cluster has its own.
        chunksize: Tasks sent to a worker at a time.
        label: What the progress bar says (:mod:`coachbot.progress`; drawn only on a terminal); by
            default the function's name (``_timing_task`` -> "timing").
        serial_below: Fewer tasks than this run in this process (never with a cluster: asked for, used).
        cluster: A Dask scheduler address (default: :func:`cluster_address`).
        logs: The folder the tasks' logs are for (through :func:`log_path`); on a cluster the logs come
            back as bytes and are written there, whole (``.part`` then renamed).
        prepare: Applied to each task here just before it is sent (e.g. read a log's bytes), so only
            the chunks in flight are held in memory.

    Raises:
        KeyboardInterrupt: Interrupted; no task is pending and the local workers are gone.
        WorkerMismatch: A cluster worker runs other coachbot code.
    """
    import time

    address = cluster_address(cluster)
    workers = workers or os.cpu_count() or 1
    tasks = list(tasks)
    prep = prepare or (lambda t: t)
    started = time.perf_counter()
    _last.clear()
    _last.update(where="serial", tasks=len(tasks), chunks=0, task_seconds=0.0, log_bytes=0, peak_kb={})
    label = label or getattr(fn, "__name__", "working").strip("_").removesuffix("_task")
    with progress.task(label, total=len(tasks)) as advance:
        if address is None and (workers <= 1 or len(tasks) < serial_below):
            out = []
            t = time.perf_counter()
            for task in tasks:
                out.append(fn(prep(task)))
                advance(1)
            _finish_stats(started, task_seconds=time.perf_counter() - t)
            return out
        chunksize = max(1, chunksize)
        chunks = [tasks[i:i + chunksize] for i in range(0, len(tasks), chunksize)]
        if address is None:
            import multiprocessing
            from concurrent.futures import ProcessPoolExecutor

            # forkserver, not fork: a child forked after this process ran HiGHS (SPEAR-IP) spins forever in
            # its next solve (its thread pool does not survive the fork); forkserver children start clean.
            executor = ProcessPoolExecutor(max_workers=min(workers, len(chunks) or 1), initializer=_ignore_sigint,
                                           mp_context=multiprocessing.get_context(START_METHOD))
            context, slots, local = None, min(workers, len(chunks) or 1), True
            _last["where"] = f"local pool ({slots} workers)"
        else:
            c = client(address)
            executor = c.get_executor()
            # sent to every worker once (code version, domain files: ~90 KB), not with every chunk
            context, local = c.scatter([_remote_context(logs)], broadcast=True, hash=False)[0], False
            slots = max(1, sum(c.nthreads().values()))
            _last["where"] = f"dask {address} ({slots} threads)"
            # the caller sized its chunks for the local cores; a cluster gets ~8 chunks per thread at most
            chunksize = min(chunksize, max(1, -(-len(tasks) // (slots * 8))))
            chunks = [tasks[i:i + chunksize] for i in range(0, len(tasks), chunksize)]
        results = _drive(executor, fn, chunks, context, prep, advance, in_flight=max(2 * slots, 4),
                         logs=None if local or shared_fs() else logs, local=local)
    _finish_stats(started)
    return [r for chunk in results for r in chunk]


def _finish_stats(started: float, task_seconds: float | None = None) -> None:
    import resource
    import time

    _last["wall_seconds"] = time.perf_counter() - started
    if task_seconds is not None:
        _last["task_seconds"] = task_seconds
        _last["peak_kb"] = {"client": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss}


def _drive(executor, fn, chunks: list[list], context, prep, advance, *, in_flight: int, logs, local: bool) -> list:
    """Submit the chunks (at most ``in_flight`` at a time), collect results in chunk order, write shipped logs."""
    from concurrent.futures import FIRST_COMPLETED, wait

    results: list = [None] * len(chunks)
    pending: dict = {}
    done: set = set()
    upcoming = iter(enumerate(chunks))

    def submit_next() -> bool:
        for i, chunk in upcoming:
            pending[executor.submit(_run_chunk, fn, [prep(t) for t in chunk], context)] = i
            return True
        return False

    try:
        while len(pending) < in_flight and submit_next():
            pass
        while pending:
            done, _ = wait(list(pending), return_when=FIRST_COMPLETED)
            while done:
                future = done.pop()
                i = pending.pop(future)
                out = future.result()
                results[i] = out["results"]
                _last["chunks"] += 1
                _last["task_seconds"] += out["seconds"]
                _last["peak_kb"][out["worker"]] = max(out["peak_kb"], _last["peak_kb"].get(out["worker"], 0))
                for name, data in out["logs"]:
                    _last["log_bytes"] += len(data)
                    if logs is not None:
                        target = Path(logs) / name
                        target.parent.mkdir(parents=True, exist_ok=True)
                        part_path(target).write_bytes(data)
                        finish_part(target)
                advance(len(out["results"]))
                submit_next()
    except BaseException:
        previous = signal.signal(signal.SIGINT, signal.SIG_IGN)  # a second Ctrl-C must not stop the clean-up
        try:
            if local:
                _end_workers(executor)
            else:
                executor.shutdown(wait=False)  # distributed's executor cancels every future it made
            # The traceback keeps this frame alive, and a Dask client forgets a future only once nothing
            # refers to it: drop this frame's references now, not whenever the garbage collector runs.
            pending.clear()
            done.clear()
            future = None  # noqa: F841
        finally:
            signal.signal(signal.SIGINT, previous)
        raise
    executor.shutdown(wait=True)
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
