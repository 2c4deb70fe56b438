"""``coachbot bench log``: what the indexed, Foxglove-typed log costs per turn against the old writer.

Real sessions are played first (the grid scenarios, ticks with a "why?" now and then), keeping each
turn's events and the session's view snapshot after it, so every writer below writes exactly the
same turns. Then, side by side in this process, interleaved, each writer writes them all into a
fresh file per run, flushing after every turn as :class:`~coachbot.session.runner.SessionRunner`
does:

- the baseline: the writer before logs were chunked: unchunked, every record straight to the file,
  events only, no indexes;
- one chunk per turn, the events only, zstd (the cost of chunking and indexing alone);
- one chunk per turn with the Foxglove topics (``foxglove.Log``, ``foxglove.Grid``), zstd: the
  new default; the same with lz4 and with uncompressed chunks;
- the other design considered: unchunked during the session, with the Foxglove topics, then
  rewritten indexed on close (``recover``'s rewrite) and renamed over the original.

"per turn" is the median over runs of the writing time divided by the turns written; "close" is the
time of :meth:`SessionRecorder.close` (plus the rewrite, for that design).
"""

from __future__ import annotations

import os
import statistics
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

SCENARIOS = ("evacuation", "minesweeper", "treasure", "sudoku", "navigation", "fire-rescue")
T0 = 1_750_000_000_000_000_000


@dataclass(frozen=True)
class Writer:
    name: str
    chunked: bool
    compression: str
    foxglove: bool
    rewrite: bool = False


WRITERS = (
    Writer("old: unchunked, events only (baseline)", False, "none", False),
    Writer("chunk per turn, zstd, events only", True, "zstd", False),
    Writer("chunk per turn, zstd, + foxglove (default)", True, "zstd", True),
    Writer("chunk per turn, lz4, + foxglove", True, "lz4", True),
    Writer("chunk per turn, uncompressed, + foxglove", True, "none", True),
    Writer("unchunked + foxglove, indexed rewrite on close", False, "none", True, rewrite=True),
)


class _Snapshot:
    """Stands in for the session: :meth:`view` returns the snapshot taken after that turn."""

    def __init__(self, view: Any):
        self._view = view

    def view(self) -> Any:
        return self._view


def _play(sid: str, seed: int, turns: int, view_times: list[float]) -> tuple[dict[str, str], dict[str, bytes], list]:
    import numpy as np

    from coachbot.registry import open_scenario
    from coachbot.session.turns import UserTurn

    rng = np.random.default_rng([15, seed])
    session = open_scenario(sid, seed=seed)

    def view() -> Any:
        t0 = time.perf_counter()
        snapshot = session.view()
        view_times.append(time.perf_counter() - t0)
        return snapshot

    played = [(session.start(), view())]
    while len(played) <= turns and not session.finished:
        turn = UserTurn.say("why?") if rng.random() < 0.2 else UserTurn.tick()
        played.append((session.step(turn), view()))
    return dict(session.metadata()), session.attachments(), played


def _write(path: Path, session: tuple, writer: Writer) -> tuple[float, float]:
    from coachbot.session.foxglove import FoxgloveTopics, schema_bytes
    from coachbot.session.recorder import SessionRecorder
    from coachbot.session.recover import recover_log

    metadata, attachments, played = session
    rec = SessionRecorder(path, metadata=metadata, attachments=attachments, chunked=writer.chunked,
                          compression=writer.compression, start_time_ns=T0)
    topics = FoxgloveTopics() if writer.foxglove else None
    t0 = time.perf_counter()
    for i, (events, view) in enumerate(played):
        now = T0 + 1_000_000 * (i + 1)
        for event in events:
            rec.write(event, now)
        if topics is not None:
            for topic, schema, data in topics.messages(_Snapshot(view), events, now):
                rec.write_message(topic, schema, schema_bytes(schema), data, now)
        rec.flush()
    writing = time.perf_counter() - t0
    t0 = time.perf_counter()
    rec.close()
    if writer.rewrite:
        indexed = path.with_name(path.name + ".indexed")
        recover_log(path, indexed)
        os.replace(indexed, path)
    return writing, time.perf_counter() - t0


def run(quick: bool = False) -> dict:
    turns, repeats = (25, 3) if quick else (80, 7)
    view_times: list[float] = []
    sessions = [_play(sid, seed, turns, view_times) for sid in SCENARIOS for seed in ((0,) if quick else (0, 1))]
    n_turns = sum(len(s[2]) for s in sessions)
    n_events = sum(len(events) for s in sessions for events, _ in s[2])
    per_turn: dict[str, list[float]] = {w.name: [] for w in WRITERS}
    closing: dict[str, list[float]] = {w.name: [] for w in WRITERS}
    size: dict[str, int] = {}
    with tempfile.TemporaryDirectory(prefix="coachbot-bench-log-") as tmp:
        for rep in range(repeats):
            order = WRITERS if rep % 2 == 0 else WRITERS[::-1]  # interleaved, alternating order
            for writer in order:
                total_write = total_close = 0.0
                total_size = 0
                for k, session in enumerate(sessions):
                    path = Path(tmp) / f"{rep}-{WRITERS.index(writer)}-{k}.mcap"
                    w, c = _write(path, session, writer)
                    total_write, total_close = total_write + w, total_close + c
                    total_size += path.stat().st_size
                    path.unlink()
                per_turn[writer.name].append(total_write / n_turns)
                closing[writer.name].append(total_close / len(sessions))
                size[writer.name] = total_size
    base = statistics.median(per_turn[WRITERS[0].name])
    base_size = size[WRITERS[0].name]
    rows = []
    for writer in WRITERS:
        us = statistics.median(per_turn[writer.name])
        rows.append({"writer": writer.name, "us_per_turn": round(us * 1e6, 1), "ratio": round(us / base, 2),
                     "close_ms": round(statistics.median(closing[writer.name]) * 1e3, 2),
                     "kB_per_session": round(size[writer.name] / len(sessions) / 1e3, 1),
                     "size_ratio": round(size[writer.name] / base_size, 2),
                     "indexed": writer.chunked or writer.rewrite})
    return {"benchmark": "log",
            "settings": {"sessions": len(sessions), "turns": n_turns, "events": n_events, "repeats": repeats,
                         "scenarios": ",".join(SCENARIOS)},
            "rows": rows,
            "notes": [f"session.view(), which the runner calls once per turn for the grids and which the TUI calls "
                      f"anyway, took a median {statistics.median(view_times) * 1e6:.0f} us per turn (not in the "
                      "figures above: each writer gets the same snapshots).",
                      "us_per_turn: median over runs of the time to write and flush every turn, per turn; "
                      "ratio: against the old writer, run side by side in this process.",
                      "close_ms: per session, writing the summary (and, for the rewrite design, the indexed copy).",
                      "A killed chunk-per-turn log loses only the turn in progress; a killed rewrite-on-close "
                      "log is unindexed until `coachbot recover`."]}
