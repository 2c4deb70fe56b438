"""The two-rewards session (thesis Fig. 3.2/3.3): RARE infers which reward an agent doesn't know.

An agent walks a gridworld with a +10 and a +100 reward. Either a simulated agent that lacks a
factor walks (``tick`` turns), or you move it with typed directions (the first one takes over).
After every move the coach updates its belief over the 2^n comprehension hypotheses and decides,
with Algorithm 1 and a one-step rule on the cost of interrupting (no POMDP is solved), whether to tell the agent about a
reward it seems to be missing. Conditions as in the Sudoku: ``justification`` (default),
``control`` (says the route is poor, not why) and ``none``. In the two control conditions every
question about the coach's reasons (why, why not, what if, when do you, what do you do when,
what do you think it knows) gets "I'm only observing" (``grid_why_control`` / ``grid_why_none``).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from coachbot.dialogue.templates import Templates, load_templates
from coachbot.explain.predicates import PredicateSet
from coachbot.planning.grid import ACTION_NAMES
from coachbot.planning.rollout import step as mdp_step
from coachbot.scenarios.rare_games.game import RareGame
from coachbot.scenarios.rare_games.two_rewards_talk import TwoRewardsTalk
from coachbot.session.events import Event
from coachbot.scenarios.rare_games.words import phrase
from coachbot.sim.gridworld.coach import GridDecision, GridMind
from coachbot.sim.gridworld.domain import Cell, TwoRewardsDomain

_REVERSE = {"north": "south", "south": "north", "east": "west", "west": "east", "stay": "stay"}


class TwoRewardsSession(TwoRewardsTalk, RareGame):
    """One two-rewards episode with a RARE coach. See the module docstring."""

    scenario = "two-rewards"

    def __init__(self, domain: TwoRewardsDomain, *, seed: int, condition: str = "justification",
                 templates: Templates | None = None, backend: str = "pomegranate"):
        super().__init__(domain, seed=seed, condition=condition, templates=templates or load_templates("common", "rare"),
                         backend=backend)
        # The fourth generator samples "what if" rollouts on a slippery grid, so questions never
        # change what the agent or the world do next.
        self._rng_agent, self._rng_world, self._rng_talk, self.rng_questions = np.random.default_rng(self.seed).spawn(4)
        self.mind = GridMind(domain, backend=backend)
        self.grid = self.mind.grid
        self.comprehension = self.simulated_comprehension(self._rng_agent)
        self.mode = "watch"
        self.position: Cell = domain.start
        self.trail: list[Cell] = [domain.start]
        self.steps = 0
        self.score = 0.0
        self.outcome: str | None = None
        self.told: set[int] = set()
        self.pending: GridDecision | None = None
        self.last_warning: GridDecision | None = None
        self._predicates: PredicateSet | None = None
        self.last_action: str | None = None
        self.prompted = False  # "it's your move" said since the last move (said once per wait)

    # ----------------------------------------------------------------- driver interface
    @property
    def finished(self) -> bool:
        return self.outcome is not None

    def start(self) -> list[Event]:
        self._begin(mode=self.mode)
        self._emit("observation", {"what": "simulated_player", "knows": list(self.domain.space.ids(self.comprehension))})
        self.say(self.key_for("grid_intro_watch"), start=self.cell_words(self.position))
        self._emit("comprehension", self.mind.summary())
        return self._flush()

    def _on_tick(self) -> None:
        if self.finished:
            self.say(self.key_for("grid_session_over"))
        elif self.mode == "watch":
            self._agent_step()
        elif not self.prompted:  # a clock ticking while you think: say it once, not every tick
            self.prompted = True
            self.say("grid_your_move")

    def _on_say(self, text: str) -> None:
        self._answer(text)

    def view(self) -> dict[str, Any]:
        """A plain snapshot for the world view."""
        return {"passable": self.domain.passable, "factors": self.domain.factors, "position": self.position,
                "trail": tuple(self.trail), "steps": self.steps, "score": self.score, "outcome": self.outcome,
                "belief": self.mind.summary(), "mode": self.mode, "name": self.domain.name, "condition": self.condition,
                "route": tuple(self.grid.cell_of(s) for s in self.pending.route.states) if self.pending else ()}

    # ----------------------------------------------------------------- moves
    def _agent_step(self) -> None:
        if self.pending is not None:
            factor = self.pending.intervention.correction.factor
            heeds, learned = self._react(factor if self.condition == "justification" else None)
            self._emit("observation", {"what": "reaction", "heeds": heeds, "learned": learned})
            self.pending = None
            if heeds and not learned and self.last_action not in (None, "stay"):
                self.say("grid_sim_turns")
                self._move(_REVERSE[self.last_action])
                return
            if not heeds:
                self.say("grid_sim_ignores")
        lp = self.mind.hyps.log_policies(np.array([self.comprehension]))[0, self.grid.state_of(self.position)]
        p = np.exp(lp)
        action = ACTION_NAMES[int(self._rng_agent.choice(len(p), p=p / p.sum()))]
        self._move(action)

    def _react(self, factor: int | None) -> tuple[bool, bool]:
        heed_draw, learn_draw = self._rng_agent.random(), self._rng_agent.random()
        heeds = heed_draw < self.compliance.heed(self.condition)
        learned = (factor is not None and not self.comprehension >> factor & 1
                   and learn_draw < self.compliance.learn(self.condition))
        if learned:
            self.comprehension |= 1 << factor
        return heeds, learned

    def _move(self, action: str, *, reply: bool = False) -> None:
        before = self.position
        state = self.grid.state_of(before)
        nxt, reward, outcome = mdp_step(self.grid.mdp, state, ACTION_NAMES.index(action), self._rng_world)
        cell = self.grid.cell_of(nxt)
        self.position, self.steps, self.score = cell, self.steps + 1, self.score + reward
        self.last_action, self.prompted = action, False
        self.trail.append(cell)
        self._emit("world_step", {"position": list(cell), "action": action, "reward": reward,
                                  "slipped": outcome != ACTION_NAMES.index(action) and self.domain.slip > 0,
                                  "step": self.steps, "by": "player" if self.mode == "play" else "simulated_player"})
        if reply:
            if cell == before and action != "stay":
                self.say("grid_bumped", intent="move", direction=self.dir_words(action), cell=self.cell_words(before))
            elif action == "stay":
                self.say("grid_stayed", intent="move", cell=self.cell_words(cell))
            else:
                self.say("grid_moved", intent="move", direction=self.dir_words(action), cell=self.cell_words(cell))
        self.mind.observe_move(before, cell)
        self._emit("comprehension", self.mind.summary())
        if self.domain.terminal[cell]:
            self._end("terminal")
        elif self.steps >= self.domain.max_steps:
            self._end("timeout")
        else:
            self._coach_decides()

    def _end(self, outcome: str) -> None:
        self.outcome = outcome
        self.pending = None
        self._emit("episode_end", {"outcome": outcome, "steps": self.steps, "return": self.score,
                                   "interruptions": self.interruptions})
        if outcome == "terminal":
            place = next(f.place for f in self.domain.factors if f.cell == self.position)
            self.say("grid_arrived", place=place, steps=self.steps_phrase(self.steps), score=self.points(self.score))
        elif outcome == "timeout":
            self.say("grid_timeout", steps=self.steps_phrase(self.steps), score=self.points(self.score))

    # ----------------------------------------------------------------- the coach
    def _coach_decides(self) -> None:
        d = self.mind.decide(self.position, self.domain.max_steps - self.steps)
        inter = d.intervention
        factor = inter.correction.factor
        speak = inter.speak and self.condition != "none" and factor not in self.told
        reason = inter.reason
        if inter.speak and not speak:
            reason = "condition_none" if self.condition == "none" else "already_told"
        data: dict[str, Any] = {"speak": speak, "reason": reason, "numbers": inter.numbers(),
                                "route": [list(self.grid.cell_of(s)) for s in d.route.states]}
        if factor is not None:
            data["factor"] = self.domain.factors[factor].factor.id
        self._emit("decision", data)
        self.last_decision = {"decision": d, "speak": speak, "reason": reason, "posterior": self.mind.posterior()}
        if not speak:
            return
        self.told.add(factor)
        self.interruptions += 1
        self.pending = self.last_warning = d
        f = self.domain.factors[factor]
        place, end = self.mind.end_place(d.route)
        place = place or self.cell_words(end)
        highlight = [self.grid.cell_of(s) for s in d.route.states[1:]]
        if self.condition == "control":
            self.say("warn_grid_control", highlight=highlight)
            return
        if self.domain.phrasing == "algorithm1":
            first = ACTION_NAMES[d.route.actions[0]] if d.route.actions else "stay"
            self.say("algorithm1", highlight=highlight,
                      action=phrase(self.templates, "action_route", direction=self.dir_words(first)), state=place,
                      reward=f.factor.name)
        else:
            self.say("warn_grid", highlight=highlight, place=place, value=f"{d.route.total:g}",
                      factor=f.factor.name, phrase=f.factor.phrase)
        self.mind.explained(factor)
        self._emit("comprehension", self.mind.summary())

    # ----------------------------------------------------------------- conversation

    def _end_by_quit(self) -> None:
        self.outcome = "quit"
        self._emit("episode_end", {"outcome": "quit", "steps": self.steps, "return": self.score,
                                   "interruptions": self.interruptions})

    # ----------------------------------------------------------------- helpers

