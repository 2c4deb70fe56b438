"""The fire-rescue session (thesis 3.2.6.3, tasks 3-4): a coach guiding a rescuer across floors.

The rescuer heads for the room where victims were reported and knows nothing of the fires. The
coach tells it where the victims really are ("There are victims in the kitchen on the second
floor") and where the fire is ("There's fire in the north stairs: keep out"), whichever its route
needs first. Reaching a room it believed held victims, the rescuer sees it is empty. The shared
logic is :class:`~coachbot.session.spear_session.SpearTaskSession`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from coachbot.explain.phrasing import join_list
from coachbot.explain.policy_queries import RouteStats
from coachbot.session.spear_questions import Target
from coachbot.session.spear_session import Agent, SpearTaskSession
from coachbot.sim.fire_rescue import (
    FireRescueDomain,
    fire_rescue_predicates,
    fire_rescue_world,
    floor_room_phrase,
    place_of,
)

Cell = tuple[int, int]


@dataclass(frozen=True)
class FireRescueView:
    """What a world view needs to draw the building (a plain snapshot)."""

    domain: FireRescueDomain
    position: Cell
    trail: tuple[Cell, ...]
    plan: tuple[Cell, ...]
    highlight: frozenset[Cell]
    highlight_sign: int
    believed_victims: frozenset[Cell]
    steps: int
    score: float
    outcome: str | None


class FireRescueSession(SpearTaskSession):
    """One fire-rescue episode with a SPEAR coach."""

    scenario = "fire-rescue"
    dialogue = "fire-rescue"
    prefix = "fire"

    def __init__(self, domain: FireRescueDomain, *, seed: int, condition: str = "coach", templates=None):
        super().__init__(domain, seed=seed, condition=condition, templates=templates)

    def make_world(self):
        return fire_rescue_world(self.domain)

    def make_predicates(self):
        return fire_rescue_predicates(self.domain, self.world, self.templates)

    def start_state(self) -> int:
        return self.world.state(self.domain.start)

    def label(self, state: int) -> Cell:
        return self.world.cell(state)

    def coords(self) -> np.ndarray:
        return self.world.grid.cells

    def intro(self) -> tuple[str, dict[str, Any]]:
        d = self.domain
        if not d.reported:
            return "intro_unreported", {}
        rooms = [floor_room_phrase(d, d.room(room), floor, self.templates) for room, floor in d.reported]
        return "intro", {"reported": join_list(rooms, self._line("spear_and"))}

    def outcome_of(self, state: int) -> str:
        return "rescued" if self.world.true_enter[state] > 0 else "fire"

    def _place(self, state: int) -> str:
        return place_of(self.domain, self.world.cell(state), self.templates)

    def finish_line(self, agent: Agent) -> tuple[str, dict[str, Any]]:
        fields = {"place": self._place(agent.state), "steps": self.steps(agent.steps), "score": f"{agent.total:g}"}
        key = {"rescued": "rescued", "fire": "burned"}.get(agent.outcome or "", "timed_out")
        return key, fields

    def where_line(self, agent: Agent) -> tuple[str, dict[str, Any]]:
        r, c = self.world.cell(agent.state)
        return ("where_done" if agent.finished else "where"), {
            "place": self._place(agent.state), "row": r, "col": c, "steps": self.steps(agent.steps),
            "score": f"{agent.total:g}"}

    # ----------------------------------------------------------------- what its names mean
    def entity_target(self, kind: str, ident: str) -> Target | None:
        d, w = self.domain, self.world
        if ident == "fire":
            return Target(kind, ident, self._line("fire_word"), tuple(w.state(c) for c in d.fires))
        if ident == "victims":
            rooms = [floor_room_phrase(d, d.room(room), floor, self.templates) for room, floor in d.victims]
            cells = [c for room, floor in d.victims for c in d.room_cells(room, floor)]
            return Target(kind, ident, self._line("victims_in", rooms=join_list(rooms, self._line("spear_and"))),
                          tuple(w.state(c) for c in cells))
        return super().entity_target(kind, ident)  # floors, rooms, stairs: the predicates' own ids

    def in_place(self, target: Target) -> str:
        key = "on_place" if target.id.startswith("floor:") else "in_place"
        return self.fixed(key, place=target.place)

    def route_end(self, stats: RouteStats) -> str:
        if self.world.mdp.terminal[stats.end]:
            key = "end_rescued" if self.world.is_goal(stats.end) else "end_fire"
            return self.fixed(key, place=self._place(stats.end))
        return self.fixed("end_none")

    def view(self) -> FireRescueView:
        agent = self.agent
        assert agent is not None, "start() first"
        cells = self.world.cells
        enter, terminal = self.world.believed(agent.belief)
        believed = frozenset(cells(np.flatnonzero((enter > 0) & terminal)))
        return FireRescueView(self.domain, self.world.cell(agent.state), tuple(cells(self.trail)),
                              () if agent.finished else tuple(cells(self.plan)), frozenset(cells(self.highlight)),
                              self.highlight_sign, believed, agent.steps, agent.total, agent.outcome)
