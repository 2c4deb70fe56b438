"""The watch-mode session shared by SPEAR's study scenarios (navigation, fire rescue, cleaning).

A simulated agent acts in a :class:`~coachbot.sim.reward_belief.BeliefWorld` on its own (wrong)
belief about the rewards; each ``tick`` moves it one step under the true dynamics, after which the
coach decides with SPEAR (:func:`coachbot.scenarios.reward_tasks.coach.decide`) whether to tell it about a
reward it has wrong. When the coach speaks, the agent (and the coach's estimate of its belief) take
in the update and the agent re-plans. "why?" is answered from the decision's recorded numbers (the
cover, R_L, the returns; for a silence, the plan against R_L); help, repeat, where and quit are the
shared intents; why not / what if / what do you do when / when do you / why didn't you are answered in
:mod:`coachbot.scenarios.reward_tasks.questions`. Everything is an :class:`Event`, and the same seed and turns
give the same events.

A scenario subclasses :class:`SpearTaskSession` and fills in the hooks (its world, predicates, how a
state is written in events, what its names mean, its sentences); its words live in
``dialogues/<scenario>.toml``. The question hooks' defaults suit the grid worlds (navigation, fire
rescue); cleaning overrides them.

Conditions: ``coach`` (relaxed cover, C3, natural words), ``baseline`` (the same cover in the
thesis's template), ``exact`` (C2), ``raw`` (C1) and ``silent`` (never interrupts). ``silent`` is the
study's no-update baseline, so there the coach gives nothing away: its intro (``<intro>_silent``)
promises no help, and "why?" or a contrast question only says it is observing (its decisions are
still logged).
"""

from __future__ import annotations

from abc import abstractmethod
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from coachbot.scenarios.reward_tasks.coach import STYLES, SpearDecision, decide
from coachbot.dialogue.templates import Templates, Utterance, load_templates
from coachbot.explain.describe import update_text
from coachbot.explain.predicates import PredicateSet
from coachbot.planning.rollout import step as mdp_step
from coachbot.scenarios.conversation import Conversation
from coachbot.scenarios.reward_tasks.talk import SpearTaskTalk
from coachbot.session.events import Event
from coachbot.scenarios.reward_tasks.questions import QuestionHooks
from coachbot.sim.progress import Progress
from coachbot.sim.reward_belief import BeliefWorld, RewardBelief



@dataclass(frozen=True)
class Agent(Progress):
    """The simulated agent: where it is, what it believes, and how it has done."""

    state: int
    belief: RewardBelief


class SpearTaskSession(SpearTaskTalk, QuestionHooks, Conversation):
    """One episode of a SPEAR study scenario with a coach. Subclasses set the class attributes and hooks.

    Attributes (class):
        scenario: The scenario id.
        dialogue: The dialogue file (``dialogues/<dialogue>.toml``).
        prefix: Key prefix of the natural update sentences (``<prefix>_negative``, ...).
    """

    scenario = ""
    capability = "spear"
    dialogue = ""
    prefix = ""
    #: What a cover's over- and understatement count (``count_<unit>`` in dialogues/spear.toml), and
    #: what a C1 update lists.
    unit = "cells"
    raw_unit = "cells"

    def __init__(self, domain: Any, *, seed: int, condition: str = "coach", templates: Templates | None = None):
        super().__init__(domain, seed=seed, condition=condition,
                         templates=templates or load_templates("common", "spear", self.dialogue))
        self.world: BeliefWorld = self.make_world()
        self.predicates: PredicateSet = self.make_predicates()
        # The fourth stream samples the rollouts behind "what if ...?", so asking never changes the episode.
        self._rng_world, self._rng_talk, self._rng_coach, self.rng_ask = np.random.default_rng(self.seed).spawn(4)
        self.agent: Agent | None = None
        self.estimate: RewardBelief | None = None  # the coach's estimate of the agent's belief
        self.decision: SpearDecision | None = None
        self.last_update: SpearDecision | None = None
        self.updates: list[SpearDecision] = []
        self.trail: list[int] = []
        self.highlight: frozenset[int] = frozenset()
        self.highlight_sign = 0
        self.plan: tuple[int, ...] = ()

    # ----------------------------------------------------------------- hooks
    @abstractmethod
    def make_world(self) -> BeliefWorld:
        """The scenario's world (true rewards, and the agent's beliefs about them)."""

    @abstractmethod
    def make_predicates(self) -> PredicateSet:
        """The predicates the coach can use, over the world's states."""

    @abstractmethod
    def start_state(self) -> int:
        """The agent's start state."""

    @abstractmethod
    def label(self, state: int) -> tuple[int, int]:
        """How a state is written in events: a cell (row, col), or an object-location pair."""

    def coords(self) -> np.ndarray | None:
        """Per-state coordinates as the coach says them (a grid's cells counted from 1), or None: C1's
        raw description and "what if it goes to row 3, column 2?" use them; events keep 0-based cells."""
        return None

    def intro(self) -> tuple[str, dict[str, Any]]:
        return "intro", {}

    @abstractmethod
    def outcome_of(self, state: int) -> str:
        """The episode's outcome on entering the terminal ``state``."""

    @abstractmethod
    def finish_line(self, agent: Agent) -> tuple[str, dict[str, Any]]:
        """The dialogue key and fields of the line that ends the episode."""

    @abstractmethod
    def where_line(self, agent: Agent) -> tuple[str, dict[str, Any]]:
        """The dialogue key and fields of the answer to "where are you?"."""

    def action_name(self, state: int, action: int) -> str:
        """How the agent's move from ``state`` is logged (default: the MDP's action name)."""
        return self.world.mdp.action_names[action]

    def said_dnf(self, decision: SpearDecision) -> str:
        """The description the update used, for "why?" ("the red cells")."""
        assert decision.update is not None
        return decision.update.dnf

    def update_utterance(self, decision: SpearDecision) -> Utterance:
        """The update's sentence: the thesis's template (``baseline``) or the scenario's natural one."""
        update = decision.update
        assert update is not None
        negative = decision.sign < 0
        if self.condition == "baseline":
            return update_text(update, self.templates, self._rng_talk, baseline=True, negative=negative)
        sign = "negative" if negative else "positive"
        if update.style == "C1":
            key = None if update.no_cover else f"{self.prefix}_raw_{sign}"
        else:
            key = f"{self.prefix}_{sign}"
        return update_text(update, self.templates, self._rng_talk, negative=negative, key=key)

    # ----------------------------------------------------------------- domain parameters
    @property
    def coach_params(self):
        return self.domain.coach

    @property
    def max_steps(self) -> int:
        return self.domain.dynamics.max_steps

    @property
    def stochastic(self) -> bool:
        return self.domain.dynamics.slip > 0

    # ----------------------------------------------------------------- driver interface
    @property
    def finished(self) -> bool:
        return self.agent is not None and self.agent.finished

    @property
    def silent(self) -> bool:
        """The no-update control condition: the coach only observes and explains nothing."""
        return self.condition == "silent"

    def start(self) -> list[Event]:
        """Begin the session: the agent's prior belief, the coach's first decision."""
        self._begin()
        s = self.start_state()
        prior = self.world.observe(RewardBelief(), s)
        self.agent = Agent(s, prior)
        self.estimate = prior  # the coach knows what the agent was told before it set out
        self.trail = [s]
        self._emit("observation", {"what": "start", "cells": [list(self.label(s))], "belief": prior.to_data()})
        key, fields = self.intro()
        self.say(f"{key}_silent" if self.silent else key, **fields)
        if self.world.mdp.terminal[s]:
            self.agent = replace(self.agent, outcome=self.outcome_of(s))
            self._finish()
        else:
            self._coach_decides()
        return self._flush()

    def _on_tick(self) -> None:
        self._tick()

    def _on_say(self, text: str) -> None:
        self._answer(text)

    # ----------------------------------------------------------------- world
    def _tick(self) -> None:
        agent = self.agent
        assert agent is not None and self.estimate is not None
        if agent.finished:
            self.say("session_over")
            return
        mdp, here = self.world.mdp, agent.state
        action = int(self.world.policy(agent.belief)[here])
        nxt, reward, outcome = mdp_step(mdp, here, action, self._rng_world)
        # The agent sees where it is; the coach, watching, knows it has seen it.
        agent = replace(agent, state=nxt, steps=agent.steps + 1, total=agent.total + reward,
                        belief=self.world.observe(agent.belief, nxt))
        self.estimate = self.world.observe(self.estimate, nxt)
        self.trail.append(nxt)
        self._emit("world_step", {"position": list(self.label(nxt)), "action": self.action_name(here, action),
                                  "reward": reward, "slipped": bool(mdp.probs.shape[2] > 1 and outcome != action),
                                  "step": agent.steps})
        if mdp.terminal[nxt]:
            agent = replace(agent, outcome=self.outcome_of(nxt))
        elif agent.steps >= self.max_steps:
            agent = replace(agent, outcome="timeout")
        self.agent = agent
        if agent.finished:
            self._finish()
        else:
            self._coach_decides()

    def _finish(self) -> None:
        agent = self.agent
        assert agent is not None
        self.highlight = frozenset()
        self.plan = ()
        self._emit("episode_end", {"outcome": agent.outcome, "steps": agent.steps, "return": agent.total})
        key, fields = self.finish_line(agent)
        self.say(key, **fields)

    # ----------------------------------------------------------------- coach
    def _coach_decides(self) -> None:
        agent, estimate = self.agent, self.estimate
        assert agent is not None and estimate is not None
        c = self.coach_params
        decision = decide(self.world, self.predicates, estimate, agent.state, threshold=c.threshold, signs=c.signs,
                          style=STYLES[self.condition], k=c.rollouts, retrain=c.retrain,
                          rng=self._rng_coach if self.stochastic else None, max_steps=self.max_steps,
                          coords=self.coords(), horizon=self.max_steps - agent.steps)
        if self.silent:  # the decision event still records what it would have said
            decision = decision.silenced()
        self.decision = decision
        self.plan = decision.plan
        self._emit("decision", decision.to_data(self.label))
        if not decision.speak:
            return
        self.last_update = decision
        self.updates.append(decision)
        told = frozenset(decision.claimed) - {agent.state}  # it can see the state it is in
        self.highlight, self.highlight_sign = told, decision.sign
        self.utter(self.update_utterance(decision), highlight=[self.label(s) for s in sorted(told)])
        tell = self.world.with_bad_states if decision.sign < 0 else self.world.with_good_states
        self.agent = replace(agent, belief=tell(agent.belief, told))
        self.estimate = tell(estimate, told)
        plan = self.world.rollout_in_truth(self.estimate, agent.state, self.max_steps)
        self.plan = plan.states
        self._emit("belief", {**self.estimate.to_data(), "plan": [list(self.label(s)) for s in plan.states],
                              "plan_return": round(plan.total, 3)})

    # ----------------------------------------------------------------- conversation
    def _end_by_quit(self) -> None:
        agent = self.agent
        assert agent is not None
        self.agent = replace(agent, outcome="quit")
        self._emit("episode_end", {"outcome": "quit", "steps": agent.steps, "return": agent.total})

    def say_key(self, key: str) -> str:
        return "session_over_observing" if key == "session_over" and self.silent else key  # "why?" answers nothing here


class GridTaskSession(SpearTaskSession):
    """A SPEAR task on a grid (navigation, fire rescue): a state is a cell, said counted from 1."""

    def start_state(self) -> int:
        return self.world.state(self.domain.start)

    def label(self, state: int) -> tuple[int, int]:
        return self.world.cell(state)

    def coords(self) -> np.ndarray:
        return self.world.grid.cells + 1  # spoken from 1, as every cell the coach names

    def grid_view(self, view: type, **extra: Any) -> Any:
        """The ``view`` snapshot of the agent on the grid, with the scenario's ``extra`` fields."""
        agent = self.agent
        assert agent is not None, "start() first"
        cells = self.world.cells
        return view(domain=self.domain, position=self.world.cell(agent.state), trail=tuple(cells(self.trail)),
                    plan=() if agent.finished else tuple(cells(self.plan)), highlight=frozenset(cells(self.highlight)),
                    highlight_sign=self.highlight_sign, steps=agent.steps, score=agent.total, outcome=agent.outcome,
                    **extra)
