"""Session turns played off the UI thread: one worker thread owns the session, turns strictly in order.

Sessions are not thread-safe, and a turn can be slow (the first RARE move imports torch; a SPEAR
cover is an integer program). :class:`TurnQueue` plays every turn on ONE background thread, in the
order the turns were given, and posts each result to the app as a :class:`TurnPlayed` message
(``post_message`` is thread-safe in Textual; the worker never touches a widget). With the result it
sends the session's ``view()`` snapshot, taken on the worker thread right after the turn, so the
world view draws from a value and never reads the session while the next turn is being played.

Determinism is untouched: the same turns reach the same session in the same order, on one thread,
and :class:`~coachbot.session.runner.SessionRunner` still flushes the log after every turn.
"""

from __future__ import annotations

import threading
from collections import deque
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

from textual.message import Message
from textual.message_pump import MessagePump

from coachbot.session.events import Event
from coachbot.session.turns import UserTurn

if TYPE_CHECKING:  # imported on the worker thread: the log writer brings numpy and mcap
    from coachbot.session.runner import SessionRunner


class TurnPlayed(Message):
    """A turn has been played: its events (already logged), the world's snapshot and whether it ended."""

    def __init__(self, turn: UserTurn, events: list[Event], view: Any, finished: bool):
        super().__init__()
        self.turn = turn
        self.events = events
        self.view = view
        self.finished = finished


def asked_to_quit(events: list[Event]) -> bool:
    """The coach understood "quit": it ended the episode, or said goodbye after it had ended."""
    return any((e.kind == "episode_end" and e.data.get("outcome") == "quit")
               or (e.kind == "coach_utterance" and e.data.get("intent") == "quit") for e in events)


class TurnFailed(Message):
    """A turn raised: the app re-raises ``error`` on the UI thread (a crash, with the log kept)."""

    def __init__(self, turn: UserTurn, error: BaseException):
        super().__init__()
        self.turn = turn
        self.error = error


def session_view(session: Any) -> Any:
    """The session's ``view()`` snapshot for the world view (None for a session without one)."""
    view = getattr(session, "view", None)
    return view() if callable(view) else None


class SessionOpened(Message):
    """The session made by :meth:`TurnQueue.open` has started: its runner, first events and snapshot."""

    def __init__(self, runner: SessionRunner, events: list[Event], view: Any, finished: bool):
        super().__init__()
        self.runner = runner
        self.events = events
        self.view = view
        self.finished = finished


class OpenFailed(Message):
    """Making the session failed (a bad domain file, say): the app shows ``error`` and ends."""

    def __init__(self, error: BaseException):
        super().__init__()
        self.error = error


class TurnQueue:
    """Play ``runner``'s turns on one worker thread, in order, posting each result to ``target``.

    The thread is a daemon, so a turn that is slow (an import, an integer program) never keeps
    the process alive once the app has ended: :meth:`close` waits for it only ``timeout`` seconds,
    after which the runner (closed) drops its events instead of logging them.

    Args:
        runner: The runner (and so the session) the worker thread owns from the first :meth:`put`;
            None when :meth:`open` makes it on the worker thread.
        target: Where :class:`TurnPlayed` / :class:`TurnFailed` are posted (the app).
    """

    def __init__(self, runner: SessionRunner | None, target: MessagePump):
        self.runner = runner
        self.target = target
        self._jobs: deque[tuple[str, Any]] = deque()
        self._wake = threading.Condition()
        self._thread: threading.Thread | None = None
        self._busy = False
        self._failed = False
        self._quit = False
        self._view: Any = None
        self._closed = False

    def _submit(self, kind: str, item: Any) -> None:
        with self._wake:
            if self._closed:
                return
            self._jobs.append((kind, item))
            if self._thread is None:
                self._thread = threading.Thread(target=self._work, name="coachbot-turns", daemon=True)
                self._thread.start()
            self._wake.notify()

    def open(self, make_session: Callable[[], Any], log_path: Any) -> None:
        """Make the session and its runner on the worker thread, start it, post :class:`SessionOpened`.

        Nothing is logged (no log file made) if the queue is closed before the session is made.
        """
        self._submit("open", (make_session, log_path))

    def put(self, turn: UserTurn) -> None:
        """Queue ``turn`` behind every turn put before it (ignored once closed)."""
        self._submit("turn", turn)

    def drop_waiting(self) -> int:
        """Forget the turns not started yet; return how many were dropped (the playing one goes on)."""
        with self._wake:
            dropped = sum(kind == "turn" for kind, _ in self._jobs)
            self._jobs = deque(job for job in self._jobs if job[0] != "turn")
        return dropped

    @property
    def busy(self) -> bool:
        """Whether a job is being played or waits to be."""
        with self._wake:
            return self._busy or bool(self._jobs)

    def close(self, timeout: float | None = None) -> bool:
        """Drop the waiting turns and wait (at most ``timeout`` seconds) for the one being played.

        Idempotent. Returns whether the worker is idle: then no thread touches the runner any more.
        Otherwise the turn being played is abandoned; the runner, once closed, logs none of it.
        """
        with self._wake:
            self._closed = True
            self._jobs.clear()
            self._wake.notify_all()
            thread = self._thread
        if thread is None:
            return True
        thread.join(timeout)
        return not thread.is_alive()

    def _work(self) -> None:
        while True:
            with self._wake:
                while not self._jobs and not self._closed:
                    self._wake.wait()
                if not self._jobs:
                    return
                kind, item = self._jobs.popleft()
                self._busy = True
            try:
                if kind == "open":
                    self._open(item)
                else:
                    self._play(item)
            finally:
                with self._wake:
                    self._busy = False

    def _open(self, job: tuple[Callable[[], Any], Any]) -> None:
        make_session, log_path = job
        try:
            session = make_session()
            from coachbot.session.runner import SessionRunner  # noqa: PLC0415

            with self._wake:  # close() takes this too: either the runner exists for it to close, or none is made
                if self._closed:
                    return
                self.runner = SessionRunner(session, log_path)
            events = self.runner.start()
            view = session_view(self.runner.session)
        except BaseException as error:  # noqa: BLE001  (shown by the UI thread)
            self._failed = True
            self.target.post_message(OpenFailed(error))
            return
        self._view = view
        self.target.post_message(SessionOpened(self.runner, events, view, self.runner.finished))

    def _play(self, turn: UserTurn) -> None:
        # On the worker thread. After a failure the session may be half-way through a turn: stop.
        # After the user said quit, lines typed behind it are not played (nor logged).
        if self._failed:
            return  # the UI has stopped waiting for turns (TurnFailed)
        if self._quit:
            self.target.post_message(TurnPlayed(turn, [], self._view, self.runner.finished))
            return
        try:
            events = self.runner.step(turn)
            view = session_view(self.runner.session)
            finished = self.runner.finished
        except BaseException as error:  # noqa: BLE001  (passed to the UI thread, which re-raises it)
            self._failed = True
            self.target.post_message(TurnFailed(turn, error))
            return
        self._quit, self._view = asked_to_quit(events), view
        self.target.post_message(TurnPlayed(turn, events, view, finished))


def in_background(work: Callable[[], Any], name: str) -> threading.Thread:
    """Run ``work`` (a warm-up: imports, caches) on a daemon thread, which never delays quitting.

    Not a Textual thread worker: those run on asyncio's default executor, which the event loop
    waits for when the app ends (a torch import still running kept the process 17 s after "quit").
    """
    def run() -> None:
        try:
            work()
        except Exception:  # noqa: BLE001  (a warm-up only fills caches; the turn that needs it reports)
            pass

    thread = threading.Thread(target=run, name=name, daemon=True)
    thread.start()
    return thread


def leave_background_work(code: int) -> None:
    """End the process now with ``code``: the TUI has ended and its log is closed.

    Called by ``coachbot play`` last. Python's own shutdown waits for the interpreter's threads to
    let go (a daemon thread parsing WordNet or importing torch kept the process 1.5-3 s after
    "Session ended") and then tears the loaded modules down, which with torch, scipy and the
    planners loaded took another second after quitting the tabletop (quit within 1 s).
    Nothing is left to save (the log was closed, the terminal restored), so the process exits at
    once, whether or not a background thread is still busy.
    """
    import os
    import sys

    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except Exception:  # noqa: BLE001
            pass
    os._exit(code)
