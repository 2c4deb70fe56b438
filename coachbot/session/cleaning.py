"""The cleaning session (thesis 3.2.6.3 task 5, 3.2.9): a coach stopping a robot throwing away what isn't trash.

The robot takes the objects on the table one by one and believes every one is trash. When its plan
falls to R_L (it is about to throw away the energy drinks, a full cereal box) the coach tells it,
in the thesis's words "There's a bad reward when the energy drinks are in the trash", or naturally
"Don't throw away the energy drinks." The update styles of thesis 3.2.6.2 read as in its Fig. 3.8:
C1 the states in the robot's own terms, C2 "the red cereal or the purple cereal", C3 "the cereals".
The shared logic is :class:`~coachbot.session.spear_session.SpearTaskSession`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from coachbot.dialogue.templates import Utterance
from coachbot.explain.phrasing import dedupe_words, join_list
from coachbot.session.spear_session import Agent, SpearDecision, SpearTaskSession
from coachbot.sim.cleaning import (
    REACH,
    TABLE,
    TRASH,
    CleaningDomain,
    CleaningWorld,
    Things,
    cleaning_predicates,
)

#: Object status words in the view.
STATUSES = ("table", "trash", "left")
#: The logged action of the step from an object's place to the next object (not a choice).
NEXT_OBJECT = "next object"


@dataclass(frozen=True)
class CleaningView:
    """What a world view needs to draw the table (a plain snapshot).

    ``status[i]`` is ``"table"`` (not handled yet), ``"trash"`` or ``"left"`` (left on the table);
    ``current`` is the object the robot is at (None when done); ``named`` the objects of the last update.
    """

    domain: CleaningDomain
    status: tuple[str, ...]
    current: int | None
    phase: int
    named: frozenset[int]
    steps: int
    score: float
    outcome: str | None


class CleaningSession(SpearTaskSession):
    """One tabletop-cleaning episode with a SPEAR coach."""

    scenario = "cleaning"
    dialogue = "cleaning"
    prefix = "cleaning"

    def __init__(self, domain: CleaningDomain, *, seed: int, condition: str = "coach", templates=None):
        super().__init__(domain, seed=seed, condition=condition, templates=templates)

    def make_world(self):
        return CleaningWorld(self.domain)

    def make_predicates(self):
        predicates, self.things = cleaning_predicates(self.domain, self.templates)
        return predicates

    def start_state(self) -> int:
        return self.domain.start

    def label(self, state: int) -> tuple[int, int]:
        return self.world.pair(state)

    def intro(self) -> tuple[str, dict[str, Any]]:
        return "intro", {"n": len(self.domain.objects)}

    def outcome_of(self, state: int) -> str:
        return "cleared"

    def action_name(self, state: int, action: int) -> str:
        # Only reaching for an object is a choice; from its place the robot moves on, whatever the action.
        return super().action_name(state, action) if self.world.pair(state)[1] == REACH else NEXT_OBJECT

    # ----------------------------------------------------------------- words
    def _things(self, decision: SpearDecision) -> tuple[str, bool]:
        """The update's objects joined with "or" ("the red cereal or the purple cereal"), and if plural."""
        assert decision.update is not None
        terms: list[Things] = [self.things[j] for j in decision.update.predicates]
        text = dedupe_words(join_list([t.phrase for t in terms], self._line("cleaning_or")))
        return text, terms[-1].plural

    def _raw(self, decision: SpearDecision) -> tuple[str, str, bool]:
        """C1 in the robot's own terms: machine names and the states, as thesis 3.2.6.2's example."""
        assert decision.update is not None
        x, y = self.domain.trash_at
        indices = sorted(self.world.pair(s)[0] for s in decision.update.states)
        names = [f"obj_{i + 1}" for i in indices]
        states = ", ".join(self._line("cleaning_raw_state", object=n, x=f"{x:.2f}", y=f"{y:.2f}") for n in names)
        return join_list(names, self._line("cleaning_raw_and")), states, len(names) > 1

    def said_dnf(self, decision: SpearDecision) -> str:
        assert decision.update is not None
        if decision.update.style == "C1":
            return self._raw(decision)[0]
        return self._things(decision)[0]

    def update_utterance(self, decision: SpearDecision) -> Utterance:
        update = decision.update
        assert update is not None
        verb = self._line("cleaning_are")
        if update.style == "C1":
            objects, states, plural = self._raw(decision)
            verb = verb if plural else self._line("cleaning_is")
            key = "cleaning_baseline_raw" if self.condition == "baseline" else "cleaning_raw_negative"
            return self.templates.render(key, self._rng_talk, objects=objects, states=states, verb=verb)
        things, plural = self._things(decision)
        verb = verb if plural or len(update.predicates) > 1 else self._line("cleaning_is")
        if self.condition == "baseline":
            state = self._line("cleaning_in_trash", things=things, verb=verb)
            return self.templates.render("cleaning_baseline", self._rng_talk, state=state)
        many = plural or len(update.predicates) > 1
        return self.templates.render("cleaning_negative", self._rng_talk, things=things,
                                     it_them=self._line("cleaning_them" if many else "cleaning_it"),
                                     is_are=self._line("cleaning_are" if many else "cleaning_is"))

    # ----------------------------------------------------------------- the table
    def _status(self) -> list[str]:
        status = ["trash" if o.in_trash else "table" for o in self.domain.objects]
        for s in self.trail:
            i, phase = self.world.pair(s)
            if i < len(status) and phase in (TRASH, TABLE):
                status[i] = "trash" if phase == TRASH else "left"
        return status

    def _list(self, indices) -> str:
        names = [self.domain.objects[i].phrase for i in indices]
        return join_list(names, self._line("spear_and")) if names else self._line("nothing")

    def finish_line(self, agent: Agent) -> tuple[str, dict[str, Any]]:
        status = self._status()
        fields = {"trashed": self._list(i for i, s in enumerate(status) if s == "trash"),
                  "kept": self._list(i for i, s in enumerate(status) if s != "trash"),
                  "steps": self.steps(agent.steps), "score": f"{agent.total:g}"}
        return ("cleared" if agent.outcome == "cleared" else "timed_out"), fields

    def where_line(self, agent: Agent) -> tuple[str, dict[str, Any]]:
        if agent.finished:
            key, fields = self.finish_line(agent)
            return "where_done", fields
        i, phase = self.world.pair(agent.state)
        doing = {REACH: "doing_reach", TRASH: "doing_trash", TABLE: "doing_table"}[phase]
        handled = sum(1 for s in self._status() if s != "table")
        return "where", {"doing": self._line(doing, object=self.domain.objects[i].phrase), "done": handled,
                         "n": len(self.domain.objects), "score": f"{agent.total:g}"}

    def view(self) -> CleaningView:
        agent = self.agent
        assert agent is not None, "start() first"
        i, phase = self.world.pair(agent.state)
        named = frozenset(self.world.pair(s)[0] for s in self.highlight)
        current = None if agent.finished or i >= len(self.domain.objects) else i
        return CleaningView(self.domain, tuple(self._status()), current, phase, named, agent.steps, agent.total,
                            agent.outcome)
