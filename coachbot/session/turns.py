"""User turns: the only inputs of a session."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol

from coachbot.session.events import Event


@dataclass(frozen=True)
class UserTurn:
    """One input: let the world advance one step (``tick``) or say something (``say``)."""

    kind: str
    text: str = ""

    def __post_init__(self) -> None:
        if self.kind not in ("tick", "say"):
            raise ValueError(f"a user turn is 'tick' or 'say', got {self.kind!r}")

    def to_data(self) -> dict[str, Any]:
        return {"kind": self.kind, "text": self.text} if self.kind == "say" else {"kind": "tick"}

    @classmethod
    def from_data(cls, data: dict[str, Any]) -> "UserTurn":
        return cls(str(data["kind"]), str(data.get("text", "")))

    @classmethod
    def tick(cls) -> "UserTurn":
        return cls("tick")

    @classmethod
    def say(cls, text: str) -> "UserTurn":
        return cls("say", text)


class Session(Protocol):
    """What every scenario's session offers its drivers (TUI, headless demo, transcripts, replay)."""

    scenario: str
    seed: int
    condition: str

    def start(self) -> list[Event]: ...

    def step(self, turn: UserTurn) -> list[Event]: ...

    @property
    def finished(self) -> bool: ...

    def metadata(self) -> dict[str, str]: ...

    def attachments(self) -> dict[str, bytes]: ...
