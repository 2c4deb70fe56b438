"""The cleaning session (thesis 3.2.6.3 task 5, 3.2.9): a coach stopping a robot throwing away what isn't trash.

The robot takes the objects on the table one by one and believes every one is trash. When its plan
falls to R_L (it is about to throw away the energy drinks, a full cereal box) the coach tells it,
in the thesis's words "There's a bad reward when the energy drinks are in the trash", or naturally
"Don't throw away the energy drinks." The update styles of thesis 3.2.6.2 read as in its Fig. 3.8:
C1 the states in the robot's own terms, C2 "the red cereal or the purple cereal", C3 "the cereals".
The shared logic is :class:`~coachbot.scenarios.reward_tasks.session.SpearTaskSession`.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

from coachbot.dialogue.intents import Intent
from coachbot.scenarios.reward_tasks.vocabulary import unnamed
from coachbot.dialogue.templates import Utterance
from coachbot.explain import policy_queries as pq
from coachbot.explain.describe import Update
from coachbot.explain.phrasing import dedupe_words, join_list
from coachbot.scenarios.answers import record
from coachbot.scenarios.reward_tasks.questions import Target
from coachbot.scenarios.reward_tasks.session import Agent, SpearDecision, SpearTaskSession
from coachbot.sim.cleaning import (
    REACH,
    TABLE,
    TRASH,
    CleaningDomain,
    CleaningWorld,
    Things,
    cleaning_predicates,
    state_of,
)

#: Object status words in the view.
STATUSES = ("table", "trash", "left")
#: The logged action of the step from an object's place to the next object (not a choice).
NEXT_OBJECT = "next object"


#: Words a cleaning question may put after "the" that name no object ("the rest", "the robot").
FILLERS = frozenset(("rest", "others", "other", "robot", "table", "trash", "bin", "everything", "anything",
                     "something", "all", "one", "ones", "thing", "things", "object", "objects", "item", "items",
                     "stuff", "lot", "same", "first", "next", "last", "plan", "whole", "left", "right",
                     "middle", "front", "back", "side", "end", "way", "moment", "time", "start", "opposite",
                     "best", "usual", "rule", "reason", "robots", "kind", "type", "sort"))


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
    unit = "objects"
    raw_unit = "states"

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
    def _things(self, decision: SpearDecision, joiner: str = "cleaning_or") -> tuple[str, bool]:
        """The update's objects joined with "or" ("the red cereal or the purple cereal"), and if plural."""
        assert decision.update is not None
        terms: list[Things] = [self.things[j] for j in decision.update.predicates]
        text = dedupe_words(join_list([t.phrase for t in terms], self.fixed(joiner)))
        return text, terms[-1].plural

    def _raw(self, decision: SpearDecision) -> tuple[str, str, bool]:
        """C1 in the robot's own terms: machine names and the states, as thesis 3.2.6.2's example."""
        assert decision.update is not None
        x, y = self.domain.trash_at
        indices = sorted(self.world.pair(s)[0] for s in decision.update.states)
        names = [f"obj_{i + 1}" for i in indices]
        states = ", ".join(self.fixed("cleaning_raw_state", object=n, x=f"{x:.2f}", y=f"{y:.2f}") for n in names)
        return join_list(names, self.fixed("cleaning_raw_and")), states, len(names) > 1

    def said_dnf(self, decision: SpearDecision) -> str:
        assert decision.update is not None
        if decision.update.style == "C1":
            return self._raw(decision)[0]
        return self._things(decision)[0]

    def update_utterance(self, decision: SpearDecision) -> Utterance:
        update = decision.update
        assert update is not None
        verb = self.fixed("cleaning_are")
        if update.style == "C1":
            objects, states, plural = self._raw(decision)
            verb = verb if plural else self.fixed("cleaning_is")
            key = "cleaning_baseline_raw" if self.condition == "baseline" else "cleaning_raw_negative"
            return self.templates.render(key, self._rng_talk, objects=objects, states=states, verb=verb)
        things, plural = self._things(decision)
        verb = verb if plural or len(update.predicates) > 1 else self.fixed("cleaning_is")
        if self.condition == "baseline":
            state = self.fixed("cleaning_in_trash", things=things, verb=verb)
            return self.templates.render("cleaning_baseline", self._rng_talk, state=state)
        many = plural or len(update.predicates) > 1
        return self.templates.render("cleaning_negative", self._rng_talk, things=things,
                                     it_them=self.fixed("cleaning_them" if many else "cleaning_it"),
                                     is_are=self.fixed("cleaning_are" if many else "cleaning_is"))

    # ----------------------------------------------------------------- what its names mean
    def _members(self, ident: str) -> list[int]:
        objects = self.domain.objects
        if ident.startswith("type:"):
            return [i for i, o in enumerate(objects) if o.type == ident[5:]]
        if ident.startswith("colour:"):
            return [i for i, o in enumerate(objects) if o.colour == ident[7:]]
        return [i for i, o in enumerate(objects) if o.id == ident]

    def entity_target(self, kind: str, ident: str) -> Target | None:
        members = self._members(ident)
        if not members:
            return None
        if ident.startswith("type:") and len(members) == 1:  # "the wrapper": this table's only one, by name
            place = self.domain.objects[members[0]].phrase
        elif ident.startswith("type:"):
            place = self.fixed("cleaning_type", plural=self.domain.types[ident[5:]])
        elif ident.startswith("colour:"):
            place = self.fixed("cleaning_colour", colour=ident[7:])
        else:
            place = self.domain.objects[members[0]].phrase
        return Target(kind, ident, place, tuple(state_of(i, TRASH) for i in members),
                      tuple(state_of(i, REACH) for i in members))

    def in_place(self, target: Target) -> str:
        return target.place  # "what do you do with the cereals?": the lines say "with", "of"

    def answer_unknown_name(self, intent: Intent) -> bool:
        """"What if you throw away the laptop?": there is no laptop on this table; say what there is."""
        name = unnamed(intent.text, self.parser.vocabulary, FILLERS)
        if name is None:
            return False
        record(self, intent.name, intent.slots, unknown=name)
        objects = [o.phrase for o in self.domain.objects]
        self.say("no_such_object", intent=intent.name, name=name, objects=self.join(objects))
        return True

    def decision_states(self) -> list[int]:
        """Reaching for an object not already in the trash: the only states where the robot chooses."""
        reach = [state_of(i, REACH) for i, o in enumerate(self.domain.objects) if not o.in_trash]
        return pq.decision_states(self.world.mdp, candidates=reach)

    def alternative(self, target: Target) -> tuple[list[pq.Phase], str]:
        best = self.world.policy(self.world.true_belief)
        if target.action is not None and not target.where:  # "what if you throw everything away?"
            rest = [s for s in self.decision_states() if s >= self.agent.state]
            return ([pq.Phase(pq.overridden(best, {s: target.action for s in rest}))],
                    self.fixed("alt_label_all", action=self.action_word(target.action)))
        if target.action is not None:
            return super().alternative(target)
        # An object named alone: the other choice from the recommendation's, for each of its objects.
        flipped = {s: 1 - int(best[s]) for s in target.where}
        acts = set(flipped.values())
        label = (self.fixed("alt_label_act", action=self.action_word(acts.pop()), place=target.place)
                 if len(acts) == 1 else self.fixed("alt_label_flip", place=target.place))
        return [pq.Phase(pq.overridden(best, flipped))], label

    def route_end(self, stats: pq.RouteStats) -> str:
        if stats.first_bad is None:
            return self.fixed("end_clean")
        first = self.domain.objects[self.world.pair(stats.first_bad)[0]].phrase
        n = int(stats.bad_entered)
        key = {1: "end_bad_one", 2: "end_bad_two"}.get(n, "end_bad")
        return self.fixed(key, object=first, n=n - 1)

    def describe(self, targets, avoid) -> Update:
        # The predicates are about objects in the trash; a choice (reaching for i) is said by i's trash state.
        update = pq.describe_states(self.predicates, [s + TRASH for s in targets], [s + TRASH for s in avoid],
                                    templates=self.templates)
        return replace(update, states=tuple(s - TRASH for s in update.states))

    def cover_text(self, update: Update) -> str:
        if update.style == "C1":
            return self._list(sorted({self.world.pair(s)[0] for s in update.states}))
        terms = [self.things[j].phrase for j in update.predicates]
        return dedupe_words(join_list(terms, self.fixed("spear_and")))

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
        return join_list(names, self.fixed("spear_and")) if names else self.fixed("nothing")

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
        return "where", {"doing": self.fixed(doing, object=self.domain.objects[i].phrase), "done": handled,
                         "n": len(self.domain.objects), "score": f"{agent.total:g}"}

    def view(self) -> CleaningView:
        agent = self.agent
        assert agent is not None, "start() first"
        i, phase = self.world.pair(agent.state)
        named = frozenset(self.world.pair(s)[0] for s in self.highlight)
        current = None if agent.finished or i >= len(self.domain.objects) else i
        return CleaningView(self.domain, tuple(self._status()), current, phase, named, agent.steps, agent.total,
                            agent.outcome)
