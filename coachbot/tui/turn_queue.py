"""Session turns played off the UI thread: one worker thread owns the session, turns strictly in order.

Sessions are not thread-safe, and a turn can be slow (the first RARE move imports torch; a SPEAR
cover is an integer program). :class:`TurnQueue` plays every turn on ONE background thread, in the
order the turns were given, and posts each result to the app as a :class:`TurnPlayed` message
(``post_message`` is thread-safe in Textual; the worker never touches a widget). With the result it
sends the session's ``view()`` snapshot, taken on the worker thread right after the turn, so the
world view draws from a value and never reads the session while the next turn is being played.

Determinism is untouched: the same turns reach the same session in the same order, on one thread,
and :class:`~coachbot.session.driver.SessionRunner` still flushes the log after every turn.
"""

from __future__ import annotations

from concurrent.futures import Future, ThreadPoolExecutor
from typing import Any

from textual.message import Message
from textual.message_pump import MessagePump

from coachbot.session.driver import SessionRunner
from coachbot.session.events import Event
from coachbot.session.turns import UserTurn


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


class TurnQueue:
    """Play ``runner``'s turns on one worker thread, in order, posting each result to ``target``.

    Args:
        runner: The runner (and so the session) the worker thread owns from the first :meth:`put`.
        target: Where :class:`TurnPlayed` / :class:`TurnFailed` are posted (the app).
    """

    def __init__(self, runner: SessionRunner, target: MessagePump):
        self.runner = runner
        self.target = target
        # One thread: its FIFO work queue is what keeps the turns in the order they were put.
        self._executor = ThreadPoolExecutor(max_workers=1, thread_name_prefix="coachbot-turns")
        self._futures: list[Future[None]] = []
        self._failed = False
        self._quit = False
        self._view: Any = None
        self._closed = False

    def put(self, turn: UserTurn) -> None:
        """Queue ``turn`` behind every turn put before it (ignored once closed)."""
        if self._closed:
            return
        self._futures = [f for f in self._futures if not f.done()]
        self._futures.append(self._executor.submit(self._play, turn))

    def drop_waiting(self) -> int:
        """Forget the turns not started yet; return how many were dropped (the playing one goes on)."""
        dropped = sum(f.cancel() for f in self._futures)
        self._futures = [f for f in self._futures if not f.cancelled()]
        return dropped

    def close(self) -> None:
        """Drop the waiting turns and wait for the one being played, whose events are then in the log.

        Idempotent. After it returns no thread touches the runner, so it can be closed.
        """
        self._closed = True
        self._executor.shutdown(wait=True, cancel_futures=True)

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
