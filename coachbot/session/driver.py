"""The one loop every front end shares: start a session, feed it turns, record every event.

The TUI, the headless demo, transcript replay and log replay all drive a session through
:class:`SessionRunner`; none of them has session logic of its own. The log is flushed after every
completed turn, so a session killed at any point leaves a readable log of every turn so far.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from datetime import datetime, timezone
from functools import lru_cache
from pathlib import Path

from coachbot.session.events import Event
from coachbot.session.recorder import SessionRecorder
from coachbot.session.turns import Session, UserTurn


def default_log_path(scenario: str, seed: int) -> Path:
    """``$COACHBOT_LOG_DIR`` (default ``./logs``) / ``<scenario>-<UTC time>-seed<N>.mcap``."""
    folder = Path(os.environ.get("COACHBOT_LOG_DIR", "logs"))
    stamp = datetime.now(timezone.utc).strftime("%Y%m%dT%H%M%S%fZ")
    return folder / f"{scenario}-{stamp}-seed{seed}.mcap"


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
        if self.log_path is not None:
            self.log_path.parent.mkdir(parents=True, exist_ok=True)
            metadata = dict(session.metadata())
            metadata.setdefault("wordnet", wordnet_status())  # grounding falls back to it: replays need the same
            self.recorder = SessionRecorder(self.log_path, metadata=metadata, attachments=session.attachments())

    def start(self) -> list[Event]:
        return self._record(self.session.start())

    def step(self, turn: UserTurn) -> list[Event]:
        return self._record(self.session.step(turn))

    def _record(self, events: list[Event]) -> list[Event]:
        self.events.extend(events)
        if self.recorder is not None:
            now = self.clock()
            for event in events:
                self.recorder.write(event, now)
            self.recorder.flush()
        return events

    @property
    def finished(self) -> bool:
        return self.session.finished

    def close(self) -> Path | None:
        """Finish the log (idempotent) and return its path."""
        if self.recorder is not None:
            self.recorder.close()
        return self.log_path

    def __enter__(self) -> "SessionRunner":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
