"""The one loop every front end shares: start a session, feed it turns, record every event.

The TUI, the headless demo, transcript replay and log replay all drive a session through
:class:`SessionRunner`; none of them has session logic of its own. The log is flushed after every
completed turn (which closes that turn's chunk), so a session killed at any point leaves a readable
log of every turn so far. Beside the events, each turn adds the Foxglove views of
:mod:`coachbot.session.foxglove` (the lines said, the world grid, the belief heatmap).

Log times come from the runner's clock (wall time by default, injected by tests and simulated
studies): one reading per turn, never going backwards, used as both log and publish time of every
message of that turn and as the log time of the attachments (the clock's first reading).
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from functools import lru_cache
from pathlib import Path

from coachbot.errors import LogError
from coachbot.paths import domains_dir
from coachbot.session.events import Event
from coachbot.session.foxglove import FoxgloveTopics, schema_bytes
from coachbot.session.recorder import SessionRecorder
from coachbot.session.turns import Session, UserTurn


def portable_domain_path(path: str) -> str:
    """The domain file as a log names it: never an absolute path of this machine.

    A file under ``domains/`` is named from there (``evacuation/tutorial.toml``), one under the
    working folder relative to it, any other by its file name; ``<generated>`` and the like stay.
    """
    if not path or path.startswith("<"):
        return path
    p = Path(path)
    if not p.is_absolute():
        return p.as_posix()
    for root in (domains_dir(), Path.cwd()):
        try:
            return p.resolve().relative_to(root.resolve()).as_posix()
        except (ValueError, OSError):
            continue
    return p.name


@lru_cache(maxsize=1)
def wordnet_status() -> str:
    """``yes`` when the WordNet corpus can be found here, else ``no`` (a path check, not a load)."""
    from coachbot.wordnet_setup import find_wordnet  # noqa: PLC0415

    return "yes" if find_wordnet().ok else "no"


class SessionRunner:
    """Drive ``session`` and write its events to an MCAP log at ``log_path`` (None: no log).

    Args:
        session: A not yet started session.
        log_path: Where to write the log; parent folders are created.
        clock: Nanosecond clock for log times (injected so tests and replays can fix it).

    Raises:
        LogError: A file is already at ``log_path`` (the CLI's ``--overwrite`` removes it first).
    """

    def __init__(self, session: Session, log_path: str | Path | None, *, clock: Callable[[], int] = time.time_ns):
        self.session = session
        self.clock = clock
        self.events: list[Event] = []
        self.log_path = Path(log_path) if log_path is not None else None
        self.recorder: SessionRecorder | None = None
        self._last_time = 0
        self._foxglove = None
        # Held while a turn is written and while closing: a front end that gave up waiting for a
        # slow turn (the TUI's quit) closes the log, and the turn, when done, is then not logged.
        self._lock = threading.Lock()
        self._closed = False
        if self.log_path is not None:
            try:
                self.log_path.parent.mkdir(parents=True, exist_ok=True)
            except OSError as exc:
                raise LogError(f"{self.log_path}: cannot create its folder {self.log_path.parent}: "
                               f"{exc.strerror or exc}") from None
            metadata = dict(session.metadata())
            if "domain" in metadata:
                metadata["domain"] = portable_domain_path(metadata["domain"])
            metadata.setdefault("wordnet", wordnet_status())  # grounding falls back to it: replays need the same
            self.recorder = SessionRecorder(self.log_path, metadata=metadata, attachments=session.attachments(),
                                            start_time_ns=self._now())
            self._foxglove = FoxgloveTopics()

    def start(self) -> list[Event]:
        return self._record(self.session.start())

    def step(self, turn: UserTurn) -> list[Event]:
        return self._record(self.session.step(turn))

    def _record(self, events: list[Event]) -> list[Event]:
        with self._lock:
            if self._closed:
                return events  # finished after the log was closed: not part of the session
            self._write(events)
        return events

    def _write(self, events: list[Event]) -> None:
        self.events.extend(events)
        if self.recorder is not None:
            now = self._now()
            for event in events:
                self.recorder.write(event, now)
            for topic, schema, data in self._foxglove.messages(self.session, events, now):
                self.recorder.write_message(topic, schema, schema_bytes(schema), data, now)
            self.recorder.flush()

    def _now(self) -> int:
        """The clock's reading, held at the last one if the clock went back (log times never decrease)."""
        self._last_time = max(self._last_time, int(self.clock()))
        return self._last_time

    @property
    def finished(self) -> bool:
        return self.session.finished

    def close(self) -> Path | None:
        """Finish the log (idempotent) and return its path; turns finished after it are not logged."""
        with self._lock:
            self._closed = True
            if self.recorder is not None:
                self.recorder.close()
        return self.log_path

    def __enter__(self) -> "SessionRunner":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
