"""How far a simulated agent has come in its episode (the evacuee's and the SPEAR tasks' agent's state)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True, kw_only=True)
class Progress:
    """Steps taken, reward collected so far, and how the episode ended (None while it goes on).

    The fields are keyword-only, so an agent's own fields (where it is, what it believes) come first.
    """

    steps: int = 0
    total: float = 0.0
    outcome: str | None = None

    @property
    def finished(self) -> bool:
        return self.outcome is not None
