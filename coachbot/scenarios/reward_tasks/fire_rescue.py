"""The fire-rescue session (thesis 3.2.6.3, tasks 3-4): a coach guiding a rescuer across floors.

The rescuer heads for the room where victims were reported and knows nothing of the fires. The
coach tells it where the victims really are ("There are victims in the kitchen on the second
floor") and where the fire is ("There's fire in the north stairs: keep out"), whichever its route
needs first. Reaching a room it believed held victims, the rescuer sees it is empty. The shared
logic is :class:`~coachbot.scenarios.reward_tasks.session.SpearTaskSession`.

Questions may name floors from where the rescuer is ("why not go upstairs?", "the stairs down"):
they resolve against the floor of its cell, and where there is no floor that way the coach says so.
A route to a place that stops before it (victims or a fire on the way) says so too.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from coachbot.scenarios.reward_tasks.vocabulary import ORDINALS
from coachbot.explain.phrasing import join_list, phrase
from coachbot.explain.policy_queries import RouteStats
from coachbot.scenarios.answers import record
from coachbot.scenarios.reward_tasks.questions import Target
from coachbot.scenarios.reward_tasks.navigation import NavigationView
from coachbot.scenarios.reward_tasks.session import Agent, GridTaskSession
from coachbot.sim.fire_rescue import (
    FireRescueDomain,
    fire_rescue_predicates,
    fire_rescue_world,
    flight_from,
    floor_room_phrase,
    floors_around,
    place_of,
    stairwell_flights,
    walking_distance,
)

Cell = tuple[int, int]
#: The ways a place can lie from the rescuer's floor (``floor@up``, ``stairs@down``, ``flight:<id>@up``).
WAYS = ("up", "down")


@dataclass(frozen=True)
class FireRescueView(NavigationView):
    """What a world view needs to draw the building (a plain snapshot): the grid's, and where the
    rescuer believes the victims are."""

    domain: FireRescueDomain  # type: ignore[assignment]
    believed_victims: frozenset[Cell] = frozenset()


class FireRescueSession(GridTaskSession):
    """One fire-rescue episode with a SPEAR coach."""

    scenario = "fire-rescue"
    dialogue = "fire-rescue"
    prefix = "fire"

    def make_world(self):
        return fire_rescue_world(self.domain)

    def make_predicates(self):
        return fire_rescue_predicates(self.domain, self.world, self.templates)

    def intro(self) -> tuple[str, dict[str, Any]]:
        d = self.domain
        if not d.reported:
            return "intro_unreported", {}
        rooms = [floor_room_phrase(d, d.room(room), floor, self.templates) for room, floor in d.reported]
        return "intro", {"reported": join_list(rooms, self.fixed("spear_and"))}

    def outcome_of(self, state: int) -> str:
        return "rescued" if self.world.true_enter[state] > 0 else "fire"

    def place(self, state: int) -> str:
        return place_of(self.domain, self.world.cell(state), self.templates)

    def finish_line(self, agent: Agent) -> tuple[str, dict[str, Any]]:
        fields = {"place": self.place(agent.state), "steps": self.steps(agent.steps), "score": f"{agent.total:g}"}
        key = {"rescued": "rescued", "fire": "burned"}.get(agent.outcome or "", "timed_out")
        return key, fields

    def where_line(self, agent: Agent) -> tuple[str, dict[str, Any]]:
        r, c = self.world.cell(agent.state)
        return ("where_done" if agent.finished else "where"), {
            "place": self.place(agent.state), "row": r + 1, "col": c + 1, "steps": self.steps(agent.steps),
            "score": f"{agent.total:g}"}

    # ----------------------------------------------------------------- what its names mean
    def entity_target(self, kind: str, ident: str) -> Target | None:
        d, w = self.domain, self.world
        if ident == "fire":
            return Target(kind, ident, self.fixed("fire_word"), tuple(w.state(c) for c in d.fires))
        if ident == "victims":
            rooms = [floor_room_phrase(d, d.room(room), floor, self.templates) for room, floor in d.victims]
            cells = [c for room, floor in d.victims for c in d.room_cells(room, floor)]
            return Target(kind, ident, self.fixed("victims_in", rooms=join_list(rooms, self.fixed("spear_and"))),
                          tuple(w.state(c) for c in cells))
        if ident == "stairs":  # every stairwell, all its flights
            stairs = [f"rooms:{r.id}" for r in d.rooms if r.kind == "stairs"]
            return self._union(kind, ident, self.fixed("fire_stairs_word"), stairs)
        if ident == "floor@here":  # "this floor": the rescuer's own (none on the stairs between floors)
            here = d.floor_of.get(self.world.cell(self.agent.state)) if self.agent is not None else None
            return None if here is None else self.predicate_target(kind, f"floor:{here}", f"floor:{here}")
        base, _, way = ident.rpartition("@")
        if way in WAYS:
            return self.relative_target(kind, base, way)
        return super().entity_target(kind, ident)  # floors, rooms, stairs: the predicates' own ids

    def relative_target(self, kind: str, base: str, way: str) -> Target | None:
        """The floor above / below the rescuer's, or the stairs up / down from it (``base`` is
        ``floor``, ``stairs`` or ``flight:<stairwell>``), as that floor's or those flights' predicates;
        None when there is none that way (see :meth:`answer_unresolved`)."""
        if self.agent is None:
            return None
        d, cell = self.domain, self.world.cell(self.agent.state)
        if base == "floor":
            below, above = floors_around(d, cell)
            floor = above if way == "up" else below
            return None if floor is None else self.predicate_target(kind, f"floor:{floor}", f"floor:{floor}")
        upper = flight_from(d, cell, way)
        if upper is None:
            return None
        stairwell = base.partition(":")[2] or None
        ids = [f"flight:{room}@{upper}" for room, flights in stairwell_flights(d, stairwell).items()
               if upper in flights]
        words = d.room(stairwell).phrase if stairwell else self.fixed("fire_stairs_word")
        key = "fire_stairs_up" if way == "up" else "fire_stairs_down"
        place = phrase(key, self.templates, room=words, floor=d.floors[upper - 1 if way == "up" else upper - 2])
        return self._union(kind, "+".join(ids), place, ids)

    def _union(self, kind: str, ident: str, place: str, predicate_ids: list[str]) -> Target | None:
        """The states of several predicates together, said as ``place`` (None if none of them exists)."""
        found = [t for t in (self.predicate_target(kind, i, i) for i in predicate_ids) if t is not None]
        if not found:
            return None
        return Target(kind, ident, place, tuple(sorted({x for t in found for x in t.states})))

    def answer_unresolved(self, intent: str, slots: dict[str, str]) -> bool:
        """"Why not go upstairs?" on the top floor: say there is no floor (or flight) that way."""
        ident = slots.get("alternative") or slots.get("region") or ""
        if ident.startswith("nofloor:") or ident == "floor:any":
            return self._no_such_floor(intent, slots, ident)
        base, _, way = ident.rpartition("@")
        if way not in WAYS or self.agent is None:
            return False
        d, cell = self.domain, self.world.cell(self.agent.state)
        below, above = floors_around(d, cell)
        here = d.floor_of.get(cell)
        floor = above if way == "up" else below
        if floor is None:
            key, fields = f"no_floor_{way}", {"floor": d.floors[here - 1] if here else self.place(self.agent.state)}
        elif base.startswith("flight:"):  # the floor is there, but this stairwell has no flight to it
            key, fields = f"no_flight_{way}", {"stairs": d.room(base.partition(":")[2]).phrase,
                                               "floor": d.floors[floor - 1]}
        else:
            return False
        record(self, intent, slots, relative=way, floor=here, below=below, above=above, floors=len(d.floors))
        self.say(key, intent=intent, **fields)
        return True

    def _no_such_floor(self, intent: str, slots: dict[str, str], ident: str) -> bool:
        """"What if I go to the fourth floor?" in a three-floor building, or a floor not said: name the floors."""
        floors = self.join(list(self.domain.floors))
        if ident == "floor:any":
            record(self, intent, slots, floors=len(self.domain.floors))
            self.say("which_floor", intent=intent, floors=floors)
            return True
        n = int(ident.partition(":")[2])
        record(self, intent, slots, floor=n, floors=len(self.domain.floors))
        key = "no_such_floor_one" if len(self.domain.floors) == 1 else "no_such_floor"  # "has 1 floors"
        self.say(key, intent=intent, floor=self.fixed("floor_ordinal", ordinal=ORDINALS[n - 1]),
                  floors=floors, n=len(self.domain.floors))
        return True

    def in_place(self, target: Target) -> str:
        key = "on_place" if target.id.startswith("floor:") else "in_place"
        return self.fixed(key, place=target.place)

    def route_end(self, stats: RouteStats) -> str:
        if self.world.mdp.terminal[stats.end]:
            key = "end_rescued" if self.world.is_goal(stats.end) else "end_fire"
            return self.fixed(key, place=self.place(stats.end))
        return self.fixed("end_none")

    def fell_short(self, target: Target, stats: RouteStats) -> tuple[str, dict[str, Any]]:
        """"It never gets to the kitchen on the third floor: the route ends in the kitchen on the second
        floor, 13 steps short of it" when the rollout stopped first (at victims or a fire on the way)."""
        if stats.reached >= 1.0 or not target.states:
            return "", {}
        end = self.world.cell(stats.end)  # sampled: the most common end of all the tries
        numbers: dict[str, Any] = {"reached": round(stats.reached, 3), "end": list(end),
                                   "end_place": self.place(stats.end)}
        at = numbers["end_place"]  # unnamed stairs: "between the floors"
        if self.domain.room_at(end) is not None or end in self.domain.floor_of:
            at = self.fixed("ends_in" if self.domain.room_at(end) is not None else "ends_on", place=at)
        if stats.samples > 1:
            numbers["missed"] = round((1.0 - stats.reached) * stats.samples)
            return self.fixed("route_short_risk", place=target.place, missed=numbers["missed"],
                              samples=stats.samples, at=at), {"fell_short": numbers}
        short = numbers["steps_short"] = walking_distance(self.domain, end, [self.world.cell(x) for x in target.states])
        key = "route_short" if short is not None else "route_short_cut"
        return self.fixed(key, place=target.place, at=at, short=self.steps(short or 0)), {"fell_short": numbers}

    def view(self) -> FireRescueView:
        assert self.agent is not None, "start() first"
        enter, terminal = self.world.believed(self.agent.belief)
        believed = frozenset(self.world.cells(np.flatnonzero((enter > 0) & terminal)))
        return self.grid_view(FireRescueView, believed_victims=believed)
