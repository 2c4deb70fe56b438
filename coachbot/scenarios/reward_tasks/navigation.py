"""The navigation session (thesis 3.2.6.3, tasks 1-2): a coach watching an agent cross a coloured grid.

The agent takes what it believes is the cheapest path to a goal and knows nothing of what the
coloured cells are worth. When its route falls to R_L the coach tells it, negatively ("Keep off the
red cells") or positively ("Head for the blue cells"). The shared logic is
:class:`~coachbot.scenarios.reward_tasks.session.SpearTaskSession`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any


from coachbot.explain.policy_queries import RouteStats
from coachbot.scenarios.map_view import MapView
from coachbot.scenarios.reward_tasks.questions import Target
from coachbot.scenarios.reward_tasks.session import Agent, GridTaskSession
from coachbot.sim.navigation import (
    NavigationDomain,
    navigation_predicates,
    navigation_world,
)

Cell = tuple[int, int]


@dataclass(frozen=True)
class NavigationView(MapView):
    """What a world view needs to draw the grid: the map view's, the domain, and whether the coach's last
    update was of a bad (-1) or a good (+1) reward."""

    domain: NavigationDomain
    highlight_sign: int


class NavigationSession(GridTaskSession):
    """One navigation episode with a SPEAR coach."""

    scenario = "navigation"
    dialogue = "navigation"
    prefix = "navigation"

    def make_world(self):
        return navigation_world(self.domain)

    def make_predicates(self):
        return navigation_predicates(self.domain, self.world, self.templates)

    def outcome_of(self, state: int) -> str:
        return "goal" if self.world.true_enter[state] >= 0 else "trap"

    def place(self, cell: Cell) -> str:
        colour = self.domain.colour_at(cell)
        if cell in self.domain.goals:
            return self.fixed("place_goal")
        return self.fixed("place_colour", colour=colour.name) if colour else self.fixed("place_plain")

    def finish_line(self, agent: Agent) -> tuple[str, dict[str, Any]]:
        score = f"{agent.total:g}"
        if agent.outcome == "timeout":
            return "timed_out", {"steps": self.steps(agent.steps), "score": score}
        cell = self.world.cell(agent.state)
        colour = self.domain.colour_at(cell)
        place = self.fixed("colour_goal", colour=colour.name) if colour else self.fixed("goal_word")
        return "reached", {"place": place, "steps": self.steps(agent.steps), "score": score}

    def where_line(self, agent: Agent) -> tuple[str, dict[str, Any]]:
        r, c = self.world.cell(agent.state)
        key = "where_done" if agent.finished else "where"
        return key, {"row": r + 1, "col": c + 1, "place": self.place((r, c)), "steps": self.steps(agent.steps),
                     "score": f"{agent.total:g}"}

    # ----------------------------------------------------------------- what its names mean
    def entity_target(self, kind: str, ident: str) -> Target | None:
        d = self.domain
        if kind == "colour":
            return self.predicate_target(kind, ident, f"colour:{ident}")
        if ident == "goal":
            return Target(kind, ident, self.fixed("goal_word"), tuple(self.world.state(c) for c in d.goals))
        if ident.startswith("next_to_"):
            colour = next((c for c in d.colours if c.name.lower() == ident[len("next_to_"):]), None)
            if colour is None:
                return None
            own = set(colour.cells)
            near = sorted({(r + dr, c + dc) for r, c in own for dr, dc in ((1, 0), (-1, 0), (0, 1), (0, -1))} - own)
            states = tuple(self.world.state(x) for x in near if self.world.passable[x])
            return Target(kind, ident, self.fixed("navigation_next_to", colour=colour.name), states)
        return super().entity_target(kind, ident)

    def route_end(self, stats: RouteStats) -> str:
        crossed = ""
        if stats.first_bad is not None:
            colour = self.domain.colour_at(self.world.cell(stats.first_bad))
            crossed = self.fixed("end_crossing_one" if stats.bad_entered == 1 else "end_crossing",
                                 n=int(stats.bad_entered), colour=colour.name if colour else "")
        if not self.world.is_goal(stats.end):
            return self.fixed("end_none", crossed=crossed)
        colour = self.domain.colour_at(self.world.cell(stats.end))
        place = self.fixed("colour_goal", colour=colour.name) if colour else self.fixed("goal_word")
        return self.fixed("end_goal", place=place, crossed=crossed)

    def view(self) -> NavigationView:
        return self.grid_view(NavigationView)
