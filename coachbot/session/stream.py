"""The event stream every session shares: a turn counter, an output buffer, and ``step``'s frame.

A scenario's session sets ``turn = 0``, ``_out = []`` and ``_started = False`` in its constructor,
sets ``_started`` in ``start()``, and implements :meth:`EventStream._on_tick` and
:meth:`EventStream._on_say`. ``step`` records the user turn as the first event of the turn, then
hands it to the scenario, and returns everything the turn produced.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Any

from coachbot.errors import CoachbotError
from coachbot.session.events import Event
from coachbot.session.turns import UserTurn


class EventStream(ABC):
    """Base with the parts of a session that are the same in every scenario."""

    scenario: str
    turn: int
    _out: list[Event]
    _started: bool

    def step(self, turn: UserTurn) -> list[Event]:
        """Apply one user turn and return the events it produced."""
        if not self._started:
            raise CoachbotError("call start() before step()")
        self.turn += 1
        self._emit("user_turn", turn.to_data())
        if turn.kind == "tick":
            self._on_tick()
        else:
            self._on_say(turn.text)
        return self._flush()

    def _check_condition(self, condition: str, allowed: tuple[str, ...]) -> str:
        """Return ``condition`` if the scenario accepts it; else raise naming the ones it does."""
        if condition not in allowed:
            raise CoachbotError(f"unknown condition {condition!r} for {self.scenario}; expected one of "
                                f"{', '.join(allowed)}")
        return condition

    @abstractmethod
    def _on_tick(self) -> None:
        """Let the world advance one step."""

    @abstractmethod
    def _on_say(self, text: str) -> None:
        """Answer something the user typed."""

    def _emit(self, kind: str, data: dict[str, Any]) -> None:
        self._out.append(Event(kind, self.turn, data))

    def _flush(self) -> list[Event]:
        out, self._out = self._out, []
        return out
