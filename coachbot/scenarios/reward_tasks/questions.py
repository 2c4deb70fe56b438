"""The SPEAR study coaches' answers to contrastive and policy questions: navigation, fire rescue, cleaning.

``why_not`` / ``what_if`` roll the named alternative (a colour, a room, a floor, an object, a
direction, an action) out against the recommendation, the optimal policy of the true MDP, and say
expected score, steps and the chance of a bad outcome (:func:`coachbot.explain.policy_queries.simulate`).
``what_do_you_do_when`` / ``when_do_you`` answer Hayes and Shah's queries about the agent's policy
(as the coach estimates it) with SPEAR-IP descriptions of the state region. ``why_didnt_you``
contrasts a named alternative, or explains a silence from the logged decision numbers.

The scenario sessions say what their names mean (:meth:`SpearTaskSession.target`, a :class:`Target`)
and how their states are described; the sentences are in ``dialogues/<scenario>.toml``. Each answer
logs a ``question`` event with the numbers it is phrased from before the utterance.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from coachbot.dialogue.intents import QUESTION_INTENTS, Intent
from coachbot.explain import policy_queries as pq
from coachbot.explain.describe import Update
from coachbot.planning import grid_mdp, value_iteration
from coachbot.scenarios.answers import Speaker
from coachbot.scenarios.answers import cover_numbers as _cover_numbers
from coachbot.scenarios.answers import over as _over
from coachbot.scenarios.answers import record as _record
from coachbot.scenarios import follow_ups


#: What the answers here read of a session besides :class:`~coachbot.scenarios.answers.Speaker`; each
#: session that answers through this module has them all (tests/test_answering_protocol.py).
USES = ("action_word", "agent", "alternative", "answer_unknown_name", "answer_unresolved", "cover_text", "decision_states",
        "describe", "estimate", "example", "fell_short", "in_place", "join", "known", "max_steps", "rng_ask", "route_end",
        "said_dnf", "silent", "steps", "stochastic", "target", "updates", "world")


#: Intents answered here (the shared ones stay in SpearTaskSession._answer).
HANDLED = (*QUESTION_INTENTS, *follow_ups.FOLLOW_UP_INTENTS)
#: Within this much of the recommendation's expected score, an alternative "does as well".
SAME = 0.5


@dataclass(frozen=True)
class Target:
    """What a question names, resolved in the scenario's world.

    Attributes:
        kind: The slot kind (``colour``, ``region``, ``object``, ``direction``, ``action``, ``cell``).
        id: The entity id (``red``, ``room:kitchen@2``, ``type:cereal``, ``north``).
        place: How the coach says it ("the red cells", "the kitchen on the second floor", "the cereals").
        states: The states it names (a place: where "go through it" ends, and what "when do you go
            there" looks for); empty for a bare action.
        choices: The decision states it names (where "what do you do there" looks, and where an
            action applies: an object's reaching state); defaults to ``states``.
        action: An action of the MDP named with it ("north", "throw away"), or None.
    """

    kind: str
    id: str
    place: str
    states: tuple[int, ...] = ()
    choices: tuple[int, ...] | None = None
    action: int | None = None

    @property
    def where(self) -> tuple[int, ...]:
        return self.states if self.choices is None else self.choices


def answer(s: Speaker, intent: Intent) -> None:
    """Answer one of :data:`HANDLED` for session ``s``."""
    name, slots = intent.name, intent.slots
    if name in follow_ups.FOLLOW_UP_INTENTS:
        follow_ups.answer(s, intent)
        return
    named = any(k in slots for k in ("alternative", "object", "place", "region"))
    if s.agent is not None and not s.finished and not named and s.answer_unknown_name(intent):
        return  # the question names something this world has not got ("there's no laptop on this table")
    target = s.target(slots)
    if target is None and s.agent is not None and not s.finished and s.answer_unresolved(name, slots):
        return  # the session said why the name means nothing here ("there's no floor above this one")
    if name == "why_didnt_you" and target is None:
        _why_didnt(s)
        return
    if s.agent is None or s.finished:
        s.say("session_over", intent=name)
        return
    if s.silent and name in ("why_not", "what_if", "why_didnt_you"):
        s.say("observing_contrast", intent=name)  # the control condition compares nothing aloud
        return
    ANSWERS[name](s, name, slots, target)


def _relative(entity_id: str) -> bool:
    """Names that stand for another place here ("upstairs", "this floor") or for none ("the fourth floor")."""
    return "@" in entity_id or entity_id.startswith("nofloor:") or entity_id == "floor:any"


class QuestionHooks:
    """What a session's names mean and how its states are said: the hooks the answers call.

    The defaults suit the grid worlds (navigation, fire rescue: states are cells, the predicates
    describe cells); cleaning overrides them. Mixed into
    :class:`~coachbot.scenarios.reward_tasks.session.SpearTaskSession`, whose world, predicates, agent and
    templates they use.
    """

    def entity_target(self, kind: str, ident: str) -> Target | None:
        """What a named entity (a vocabulary id) means here, or None if it names nothing in this world."""
        return self.predicate_target(kind, ident, ident)

    def predicate_target(self, kind: str, ident: str, predicate_id: str) -> Target | None:
        """The states of one of the coach's predicates, said with its phrase (None if there is none)."""
        try:
            j = self.predicates.index(predicate_id)
        except KeyError:
            return None
        states = tuple(int(x) for x in self.predicates.states_of(j))
        return Target(kind, ident, self.predicates.predicates[j].phrase, states)

    def target(self, slots: dict[str, str]) -> Target | None:
        """The thing a question's slots name (a place, an object, an action, or a place with an action)."""
        kind, ident = slots.get("kind"), slots.get("alternative")
        if ident is None:
            kind, ident = next(((k, slots[k]) for k in ("object", "region", "colour", "direction") if k in slots),
                               (None, None))
        act = slots.get("action")
        if kind == "direction":  # "why not north?": the direction is the alternative
            act, kind, ident = ident, None, None
        action = self.world.mdp.action_names.index(act) if act in self.world.mdp.action_names else None
        if ident is None and "cell" in slots and self.coords() is not None:
            r, c = (int(v) for v in slots["cell"].split(","))
            hit = np.flatnonzero((self.coords()[:, 0] == r) & (self.coords()[:, 1] == c))
            if len(hit):
                return Target("cell", slots["cell"], self.fixed("cell_place", row=r, col=c), (int(hit[0]),),
                              action=action)
        if ident is None:
            return None if action is None else Target("action", act, self.action_word(action), action=action)
        found = self.entity_target(kind, ident)
        if found is None or (not found.states and found.choices is None):
            return None
        return found if action is None else replace(found, action=action)

    def alternative(self, target: Target) -> tuple[list[pq.Phase], str]:
        """The route a named alternative stands for, and how it is said ("heading straight for the red cells")."""
        w = self.world
        best = w.policy(w.true_belief)
        if target.action is not None and not target.where:  # one step that way, then the best
            one = pq.overridden(best, {self.agent.state: target.action})
            return ([pq.Phase(one, max_steps=1), pq.Phase(best)],
                    self.fixed("alt_label_step", action=self.action_word(target.action)))
        if target.action is not None:
            route = pq.overridden(best, {s: target.action for s in target.where})
            return [pq.Phase(route)], self.fixed("alt_label_act", action=self.action_word(target.action),
                                                 place=target.place)
        straight = pq.Phase(self._straight_to(target.states), frozenset(target.states))
        return [straight, pq.Phase(best)], self.fixed("alt_label_place", place=target.place)

    def _straight_to(self, states) -> np.ndarray:
        """The shortest way into ``states`` on the map (a grid world), whatever lies on it; of the
        shortest ways, the one that meets the fewest bad rewards. Each step costs more than any bad
        reward along a route can make up, so the route is never longer to dodge a bad cell."""
        w = self.world
        goal = np.zeros(w.passable.shape, dtype=bool)
        enter = np.zeros(w.passable.shape)
        rc = w.grid.cells
        enter[rc[:, 0], rc[:, 1]] = np.minimum(w.true_enter, 0.0)  # a good cell on the way is no reason to go
        for s in states:
            goal[w.cell(s)] = True
        step = (1.0 + float(np.abs(w.true_enter).sum())) / w.gamma ** min(self.max_steps, 200)
        grid = grid_mdp(w.passable, enter_reward=np.where(goal, 0.0, enter), terminal=goal, step_reward=-step,
                        slip=w.slip, gamma=w.gamma)
        return value_iteration(grid.mdp).policy

    def route_end(self, stats: pq.RouteStats) -> str:
        """How a (most likely) route ends, as a clause after its score: ", reaching the goal"."""
        return ""

    def answer_unresolved(self, intent: str, slots: dict[str, str]) -> bool:
        """Answer a question whose slots name nothing in this world when the session can say why
        ("there's no floor above this one"); False (the default) leaves it to "which do you mean?"."""
        return False

    def answer_unknown_name(self, intent: Intent) -> bool:
        """Answer a question that names a thing this world has not got ("the laptop"), listing what
        there is; False (the default) answers it from its slots."""
        return False

    def fell_short(self, target: Target, stats: pq.RouteStats) -> tuple[str, dict[str, Any]]:
        """A sentence for an alternative's route that ended before it got into ``target`` (at victims
        or a fire on the way), and its figures for the question event; ("", {}) by default."""
        return "", {}

    def decision_states(self) -> list[int]:
        """States where the agent still chooses, as the coach sees it: not truly or believed terminal."""
        believed_terminal = np.flatnonzero(self.world.believed(self.estimate)[1])
        return pq.decision_states(self.world.mdp, believed_terminal)

    def describe(self, targets, avoid) -> Update:
        """SPEAR-IP's description of ``targets`` (decision states) keeping off ``avoid``."""
        return pq.describe_states(self.predicates, targets, avoid, coords=self.coords(), templates=self.templates)

    def cover_text(self, update: Update) -> str:
        """A description in words: the cover's DNF, or the cells themselves (C1)."""
        if update.style != "C1":
            return update.dnf
        return self.fixed("cells_phrase_one" if len(update.states) == 1 else "cells_phrase", cells=update.dnf)

    def action_word(self, action: int | str | None) -> str:
        """How an action is said ("north", "throw away")."""
        if action is None:
            return ""
        return action if isinstance(action, str) else self.world.mdp.action_names[action]

    def _named(self) -> list[Target]:
        """The places and things this domain's vocabulary names, resolved (directions and verbs left out)."""
        found = (self.entity_target(e.kind, e.id) for e in self.parser.vocabulary.entities
                 if e.kind not in ("direction", "action") and not _relative(e.id))
        out: dict[str, Target] = {}
        for t in found:
            if t is not None:
                out.setdefault(t.place, t)  # each place once, whatever name reached it
        return list(out.values())

    def known(self) -> str:
        """Some of the names an alternative can be, for "which do you mean?"."""
        return self.join([t.place for t in self._named()[:8]])

    def example(self) -> str:
        """A place or thing of this domain to put in an example question (one still to be chosen about)."""
        named = self._named()
        live = set(self.decision_states()) if self.estimate is not None else set()
        open_ = [t for t in named if live & set(t.where)]
        return (open_ or named)[0].place if named else ""

    def in_place(self, target: Target) -> str:
        """"in the kitchen", "on the first floor": where a what-do-you-do-when question is."""
        return self.fixed("in_place", place=target.place)

# ---------------------------------------------------------------------- contrasts
def _contrast(s: Speaker, name: str, slots: dict[str, str], target: Target | None) -> None:
    if target is None:
        s.say("alt_unknown", intent=name, known=s.known())
        return
    w = s.world
    phases, label = s.alternative(target)
    rng = s.rng_ask if s.stochastic else None
    common = {"bad": w.true_enter < 0, "max_steps": s.max_steps, "rng": rng}
    here = s.agent.state
    other = pq.simulate(w.mdp, phases, here, **common)
    rec = pq.simulate(w.mdp, [pq.Phase(w.policy(w.true_belief))], here, **common)
    short, numbers = s.fell_short(target, other)
    _record(s, name, slots, target=[target.kind, target.id], alternative=other.to_data(),
            recommendation=rec.to_data(), **numbers)
    route = _route(s, "route_alt", other, label=label)
    fields = {"route": f"{route} {short}" if short else route, "mine": _route(s, "route_rec", rec)}
    if name == "what_if":
        key = "what_if"
    else:
        key = "why_not_same" if other.expected_return >= rec.expected_return - SAME else "why_not_worse"
    s.say(key, intent=name, **fields)


def _route(s: Speaker, key: str, r: pq.RouteStats, **fields: Any) -> str:
    risky = r.samples > 1
    steps = round(r.steps, 1)
    return s.fixed(key + ("_risk" if risky else ""), score=f"{round(r.expected_return, 1):g}",
                   steps=s.steps(1) if steps == 1 else s.fixed("spear_steps", n=f"{steps:g}"), bad=f"{r.p_bad:.0%}",
                   goal=f"{r.p_goal:.0%}",
                   samples=r.samples, end="" if risky else s.route_end(r), **fields)


def _why_didnt(s: Speaker) -> None:
    if s.updates:
        said = s.join([s.said_dnf(d) for d in s.updates])
        s.say("why_didnt_warned", intent="why_didnt_you", dnf=said, n=len(s.updates))
        return
    s.why(intent="why_didnt_you")


# ---------------------------------------------------------------------- policy queries
def _policy(s: Speaker):
    """The agent's policy as the coach estimates it, and the states where it still chooses."""
    return s.world.policy(s.estimate), s.decision_states()


def _when_do_you(s: Speaker, name: str, slots: dict[str, str], target: Target | None) -> None:
    mdp = s.world.mdp
    policy, live = _policy(s)
    if target is None:
        s.say("when_do_you_what", intent=name, example=s.example())
        return
    if target.action is not None:
        pool = [x for x in live if x in set(target.where)] if target.where else live
        yes, no = pq.states_taking(mdp, policy, target.action, pool)
        prefix = "when_do_you_action"
    else:
        yes, no = pq.states_routing(mdp, policy, target.states, live, max_steps=s.max_steps)
        prefix = "when_do_you_route"
    fields: dict[str, Any] = {"action": s.action_word(target.action), "place": target.place}
    if not yes or not no:
        _record(s, name, slots, target=[target.kind, target.id], yes=len(yes), no=len(no))
        s.say(prefix + ("_never" if not yes else "_always"), intent=name, **fields)
        return
    # Hayes and Shah describe the smaller side: "everywhere except X" when most states qualify.
    except_ = len(yes) > len(no)
    described, rest = (no, yes) if except_ else (yes, no)
    update = s.describe(described, rest)
    _record(s, name, slots, target=[target.kind, target.id], complement=except_, yes=len(yes), no=len(no),
            **_cover_numbers(update, described, rest))
    over = _over(s, update, rest, "desc_over_except" if except_ else "desc_over")
    s.say(prefix + ("_except" if except_ else ""), intent=name, dnf=s.cover_text(update), n=len(yes),
           m=len(yes) + len(no), over=over, **fields)


def _what_do_you_do(s: Speaker, name: str, slots: dict[str, str], target: Target | None) -> None:
    mdp = s.world.mdp
    policy, live = _policy(s)
    if target is None or not target.where:
        s.say("wdydw_what", intent=name, example=s.example())
        return
    by_action = pq.actions_in(mdp, policy, target.where, live)
    place = s.in_place(target)
    if not by_action:
        _record(s, name, slots, target=[target.kind, target.id], actions={})
        s.say("wdydw_none", intent=name, place=place)
        return
    actions = list(by_action)
    if len(actions) == 1:
        _record(s, name, slots, target=[target.kind, target.id],
                actions={a: len(x) for a, x in by_action.items()})
        m = len(by_action[actions[0]])
        key = "wdydw_one_cell" if m == 1 and s.templates.has("wdydw_one_cell") else "wdydw_one"
        s.say(key, intent=name, place=place, action=s.action_word(actions[0]), m=m)
        return
    top = by_action[actions[0]]
    rest = [x for a in actions[1:] for x in by_action[a]]
    update = s.describe(top, rest)
    _record(s, name, slots, target=[target.kind, target.id],
            actions={a: len(x) for a, x in by_action.items()}, **_cover_numbers(update, top, rest))
    others = s.join([s.fixed("action_count", action=s.action_word(a), n=len(by_action[a]),
                              dnf=s.cover_text(s.describe(by_action[a], [x for x in top + rest
                                                                         if x not in by_action[a]])))
                      for a in actions[1:]])
    s.say("wdydw", intent=name, place=place, action=s.action_word(actions[0]),
           dnf=s.cover_text(update), n=len(top), m=len(top) + len(rest), others=others, over=_over(s, update, rest))


# ---------------------------------------------------------------------- the record behind an answer


#: The answer to each question intent: ``answer(s, name, slots, target)``.
ANSWERS = {"why_not": _contrast, "what_if": _contrast, "why_didnt_you": _contrast,
           "what_do_you_do_when": _what_do_you_do, "when_do_you": _when_do_you}
