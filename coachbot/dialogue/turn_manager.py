"""The turn manager: the coach's one voice across capabilities.

Each capability decides on its own whether speaking is worth it — RARE's intervention benefit
against its cost, SPEAR's threshold R_L, VOI's V(J) - C(J) — and records that as a ``decision``
event with its numbers. The turn manager sits between those decisions and the chat:

- **Answers go out as they come.** A reply to the user's line is never held back.
- **One intervention per turn.** When several speak-decisions want the floor in the same turn, the
  one of highest priority (lowest number in :data:`PRIORITY`) speaks; the others wait in a queue
  ordered by priority, then age. The coach never talks over itself.
- **Queued advice goes stale.** A queued intervention is dropped when the same capability makes a
  newer one (it supersedes the old advice), or after ``ttl`` turns.
- **Every turn is accounted for.** :meth:`TurnManager.plan` returns a record of what was spoken,
  deferred and dropped, and of every stay-silent decision with its numbers, so an evaluator can ask
  why the coach said nothing at turn 12.

This module is pure: sessions hand it :class:`Intervention` values and get back a
:class:`TurnPlan`; :class:`coachbot.session.base.EventStream` does the event bookkeeping.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

#: Priority of each kind of speech; lower speaks first.
PRIORITY: dict[str, int] = {
    "answer": 0,         # a reply to what the user just said
    "safety": 1,         # a warning about harm (evacuation: the plan meets a fire or misses the exit)
    "correction": 2,     # repairing a misunderstanding (RARE intervention, SPEAR explanation)
    "justification": 3,  # justifying changed advice (VOI)
    "guidance": 4,       # everything else the coach volunteers
}

#: The kind of speech each capability's speak-decisions are.
CAPABILITY_KIND: dict[str, str] = {
    "evacuation": "safety",
    "rare": "correction",
    "spear": "correction",
    "voi": "justification",
    "parsec": "correction",
}


def priority_of(capability: str) -> int:
    """The priority of a speak-decision made by ``capability`` (guidance when unknown)."""
    return PRIORITY[CAPABILITY_KIND.get(capability, "guidance")]


@dataclass(frozen=True)
class Intervention:
    """What one speak-decision wants said: the decision's payload and the utterances it produced."""

    source: str
    priority: int
    turn: int
    order: int
    decision: dict[str, Any]
    utterances: tuple[dict[str, Any], ...]

    def summary(self) -> dict[str, Any]:
        return {"source": self.source, "priority": self.priority, "turn": self.turn,
                "reason": self.decision.get("reason", ""), "lines": len(self.utterances)}


@dataclass(frozen=True)
class TurnPlan:
    """What the coach does with the floor this turn, and why."""

    turn: int
    speak: Intervention | None
    deferred: tuple[Intervention, ...] = ()
    dropped: tuple[tuple[Intervention, str], ...] = ()
    silent: tuple[dict[str, Any], ...] = ()
    answers: int = 0

    def to_data(self) -> dict[str, Any]:
        return {
            "spoke": [self.speak.summary()] if self.speak is not None else [],
            "deferred": [i.summary() for i in self.deferred],
            "dropped": [dict(i.summary(), why=why) for i, why in self.dropped],
            "silent": list(self.silent),
            "answers": self.answers,
        }


@dataclass
class TurnManager:
    """Holds the queue of interventions that did not get the floor yet."""

    ttl: int = 2
    queue: list[Intervention] = field(default_factory=list)

    def plan(self, turn: int, new: list[Intervention], *, silent: list[dict[str, Any]] = (),
             answers: int = 0) -> TurnPlan:
        """Choose what speaks at ``turn`` from the queue and this turn's ``new`` interventions.

        ``silent`` are this turn's stay-silent decisions (``source``, ``reason``, ``numbers``), kept
        in the record; ``answers`` counts the replies to the user spoken this turn.
        """
        fresh_sources = {i.source for i in new}
        dropped: list[tuple[Intervention, str]] = []
        kept: list[Intervention] = []
        for old in self.queue:
            if old.source in fresh_sources:
                dropped.append((old, "superseded"))
            elif turn - old.turn > self.ttl:
                dropped.append((old, "stale"))
            else:
                kept.append(old)
        candidates = sorted(kept + list(new), key=lambda i: (i.priority, i.turn, i.order))
        speak = candidates[0] if candidates else None
        self.queue = candidates[1:]
        return TurnPlan(turn, speak, tuple(self.queue), tuple(dropped), tuple(silent), answers)


def _numbers(numbers: dict[str, Any]) -> str:
    def fmt(v: Any) -> str:
        return f"{v:.4g}" if isinstance(v, float) else str(v)
    items = [f"{k}={fmt(v)}" for k, v in numbers.items() if isinstance(v, (int, float, str, bool))]
    return f" ({', '.join(items)})" if items else ""


def explain_plan(data: dict[str, Any]) -> list[str]:
    """A ``turn_plan`` record in words, for researchers reading a log (``coachbot inspect --turn``)."""
    lines = []
    for s in data.get("spoke", []):
        when = "" if s.get("turn") is None else f", decided at turn {s['turn']}"
        lines.append(f"spoke: {s['source']}: {s['reason']}{when}")
    for s in data.get("deferred", []):
        lines.append(f"held back (the floor was taken): {s['source']}: {s['reason']}, decided at turn {s['turn']}")
    for s in data.get("dropped", []):
        lines.append(f"dropped ({s['why']}): {s['source']}: {s['reason']}, decided at turn {s['turn']}")
    for s in data.get("silent", []):
        lines.append(f"stayed silent: {s['source']}: {s['reason']}{_numbers(s.get('numbers') or {})}")
    if data.get("answers"):
        n = data["answers"]
        lines.append(f"answered the user: {n} line{'' if n == 1 else 's'}")
    return lines or ["nothing to decide: no capability wanted to speak and nobody asked"]
