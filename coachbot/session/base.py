"""The event stream every session shares: a turn counter, an output buffer, and ``step``'s frame.

A scenario's session calls ``super().__init__()`` first in its constructor (turn counter, output
buffer, turn manager), sets ``_started`` in ``start()``, and implements :meth:`EventStream._on_tick` and
:meth:`EventStream._on_say`. ``step`` records the user turn as the first event of the turn, then
hands it to the scenario, and returns everything the turn produced.

Before a turn's events leave, the :class:`~coachbot.dialogue.turn_manager.TurnManager` sees them:
coach utterances that follow a speak-decision (a ``decision`` event with ``speak`` true) belong to
that decision's intervention, and only one intervention speaks per turn — the others are held back
and queued by priority. Utterances that answer the user (they carry an ``intent``) and utterances
not tied to a decision go out in place. Each turn ends with a ``turn_plan`` event: what spoke, what
waits, what was dropped, and every stay-silent decision with its numbers.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Any

from coachbot.dialogue.turn_manager import Intervention, TurnManager, priority_of
from coachbot.errors import CoachbotError
from coachbot.session.events import Event
from coachbot.session.turns import UserTurn


class EventStream(ABC):
    """Base with the parts of a session that are the same in every scenario."""

    scenario: str
    #: Which capability's decisions this session makes (see turn_manager.CAPABILITY_KIND).
    capability: str = "coach"
    turn: int
    _out: list[Event]
    _started: bool

    def __init__(self) -> None:
        self.turn = 0
        self._out = []
        self._started = False
        self._turn_manager = TurnManager()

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
        return self._manage(out)

    def _manage(self, out: list[Event]) -> list[Event]:
        """Let the turn manager hold back all but one intervention; append the turn's record."""
        groups: list[tuple[Event, list[Event]]] = []
        silent: list[dict[str, Any]] = []
        answers = 0
        for event in out:
            if event.kind == "decision":
                if event.data.get("speak"):
                    groups.append((event, []))
                else:
                    silent.append({"source": self.capability, "reason": event.data.get("reason", ""),
                                   "numbers": event.data.get("numbers", {})})
            elif event.kind == "coach_utterance":
                if "intent" in event.data:
                    answers += 1
                elif groups:
                    groups[-1][1].append(event)
        new = [Intervention(self.capability, priority_of(self.capability), self.turn, n, decision.data,
                            tuple(u.data for u in lines))
               for n, (decision, lines) in enumerate(groups) if lines]
        held = {id(u) for _, lines in groups for u in lines}
        plan = self._turn_manager.plan(self.turn, new, silent=silent, answers=answers)
        speaking = plan.speak
        if speaking is not None and speaking.turn == self.turn:
            spoken = {id(u) for u in groups[speaking.order][1]}
            held -= spoken
        out = [e for e in out if id(e) not in held]
        if speaking is not None and speaking.turn != self.turn:
            out += [Event("coach_utterance", self.turn, dict(u)) for u in speaking.utterances]
        out.append(Event("turn_plan", self.turn, plan.to_data()))
        return out
