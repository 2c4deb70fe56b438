"""What the world views of the map scenarios (evacuation, navigation, fire rescue) draw from."""

from __future__ import annotations

from dataclasses import dataclass

Cell = tuple[int, int]


@dataclass(frozen=True)
class MapView:
    """A plain snapshot, no behaviour, of someone walking a map: where they are, the cells they came
    by and the ones they mean to take, the cells of the coach's last update, their steps and score
    so far, and how the episode ended (None while it goes on). Each scenario's view adds its world."""

    position: Cell
    trail: tuple[Cell, ...]
    plan: tuple[Cell, ...]
    highlight: frozenset[Cell]
    steps: int
    score: float
    outcome: str | None
