"""The two-rewards session (thesis Fig. 3.2/3.3): RARE infers which reward an agent doesn't know.

An agent walks a gridworld with a +10 and a +100 reward. Either a simulated agent that lacks a
factor walks (``tick`` turns), or you move it with typed directions (the first one takes over).
After every move the coach updates its belief over the 2^n comprehension hypotheses and decides,
with Algorithm 1 and the RARE-POMDP's cost of interrupting, whether to tell the agent about a
reward it seems to be missing. Conditions as in the Sudoku: ``justification`` (default),
``control`` (says the route is poor, not why) and ``none``. In the two control conditions every
question about the coach's reasons (why, why not, what if, when do you, what do you do when,
what do you think it knows) gets "I'm only observing" (``grid_why_control`` / ``grid_why_none``).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from coachbot import __version__
from coachbot.dialogue.intents import parse
from coachbot.dialogue.moves import parse_grid_move, parse_question
from coachbot.dialogue.templates import Templates, load_templates, spear_templates
from coachbot.errors import CoachbotError
from coachbot.explain.predicates import PredicateSet
from coachbot.planning.grid import ACTION_NAMES
from coachbot.planning.rollout import step as mdp_step
from coachbot.scenarios.rare_games import two_rewards_questions as questions
from coachbot.scenarios.answers import count
from coachbot.session.events import Event
from coachbot.scenarios.rare_games.observing import REASON_QUESTIONS, condition_key, observing
from coachbot.scenarios.rare_games.words import guess_line, percent, phrase
from coachbot.session.stream import EventStream
from coachbot.sim.gridworld.coach import GridDecision, GridMind
from coachbot.sim.gridworld.domain import Cell, TwoRewardsDomain
from coachbot.sim.gridworld.questions import grid_predicates
from coachbot.sim.rare_params import (
    Compliance,
    load_compliance,
    simulated_comprehension,
)

GRID_CONDITIONS = ("justification", "control", "none")
_REVERSE = {"north": "south", "south": "north", "east": "west", "west": "east", "stay": "stay"}


class TwoRewardsSession(EventStream):
    """One two-rewards episode with a RARE coach. See the module docstring."""

    scenario = "two-rewards"
    capability = "rare"

    def __init__(self, domain: TwoRewardsDomain, *, seed: int, condition: str = "justification",
                 templates: Templates | None = None, backend: str = "pomegranate"):
        super().__init__()  # the turn counter, output buffer and turn manager
        self._check_condition(condition, GRID_CONDITIONS)
        self.domain, self.seed, self.condition = domain, int(seed), condition
        self.compliance: Compliance = domain.compliance or load_compliance()
        self.templates = templates or load_templates("common", "rare")
        # The fourth generator samples "what if" rollouts on a slippery grid, so questions never
        # change what the agent or the world do next.
        self._rng_agent, self._rng_world, self._rng_talk, self._rng_questions = np.random.default_rng(self.seed).spawn(4)
        self.mind = GridMind(domain, backend=backend)
        # Modules a front end may import in the background before the first move needs them.
        self.warm_modules: tuple[str, ...] = ("pomegranate.hmm",) if backend == "pomegranate" else ()
        self.grid = self.mind.grid
        self.comprehension = self._simulated_comprehension()
        self.mode = "watch"
        self.position: Cell = domain.start
        self.trail: list[Cell] = [domain.start]
        self.steps = 0
        self.score = 0.0
        self.outcome: str | None = None
        self.told: set[int] = set()
        self.pending: GridDecision | None = None
        self.last_warning: GridDecision | None = None
        self.last_decision: dict[str, Any] | None = None  # the last speak-or-not decision, for "why (not)?"
        self._predicates: PredicateSet | None = None
        self.last_action: str | None = None
        self.prompted = False  # "it's your move" said since the last move (said once per wait)
        self.interruptions = 0
        self.last_line: str | None = None

    def _simulated_comprehension(self) -> int:
        d = self.domain
        return simulated_comprehension(d.space, d.factors, d.player, self._rng_agent)

    # ----------------------------------------------------------------- driver interface
    def metadata(self) -> dict[str, str]:
        return {"scenario": self.scenario, "domain": self.domain.path, "domain_name": self.domain.name,
                "seed": str(self.seed), "condition": self.condition, "coachbot_version": __version__}

    def attachments(self) -> dict[str, bytes]:
        source = self.domain.source
        if self.domain.compliance is None:
            source += "\n# Appended by coachbot: the compliance model this session used.\n" + self.compliance.to_toml()
        return {"domain.toml": source.encode("utf-8")}

    @property
    def finished(self) -> bool:
        return self.outcome is not None

    def start(self) -> list[Event]:
        if self._started:
            raise CoachbotError("session already started")
        self._started = True
        self._emit("session_started", {"scenario": self.scenario, "domain": self.domain.name, "seed": self.seed,
                                       "condition": self.condition, "mode": self.mode})
        self._emit("observation", {"what": "simulated_player", "knows": list(self.domain.space.ids(self.comprehension))})
        self._say(self._key("grid_intro_watch"), start=self._cell(self.position))
        self._emit("comprehension", self.mind.summary())
        return self._flush()

    def _on_tick(self) -> None:
        if self.finished:
            self._say(self._key("grid_session_over"))
        elif self.mode == "watch":
            self._agent_step()
        elif not self.prompted:  # a clock ticking while you think: say it once, not every tick
            self.prompted = True
            self._say("grid_your_move")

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
                self._say("grid_sim_turns")
                self._move(_REVERSE[self.last_action])
                return
            if not heeds:
                self._say("grid_sim_ignores")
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
                self._say("grid_bumped", intent="move", direction=self._dir(action), cell=self._cell(before))
            elif action == "stay":
                self._say("grid_stayed", intent="move", cell=self._cell(cell))
            else:
                self._say("grid_moved", intent="move", direction=self._dir(action), cell=self._cell(cell))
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
            self._say("grid_arrived", place=place, steps=self.steps_phrase(self.steps), score=self.points(self.score))
        elif outcome == "timeout":
            self._say("grid_timeout", steps=self.steps_phrase(self.steps), score=self.points(self.score))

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
        place = place or self._cell(end)
        highlight = [self.grid.cell_of(s) for s in d.route.states[1:]]
        if self.condition == "control":
            self._say("warn_grid_control", highlight=highlight)
            return
        if self.domain.phrasing == "algorithm1":
            first = ACTION_NAMES[d.route.actions[0]] if d.route.actions else "stay"
            self._say("algorithm1", highlight=highlight,
                      action=phrase(self.templates, "action_route", direction=self._dir(first)), state=place,
                      reward=f.factor.name)
        else:
            self._say("warn_grid", highlight=highlight, place=place, value=f"{d.route.total:g}",
                      factor=f.factor.name, phrase=f.factor.phrase)
        self.mind.explained(factor)
        self._emit("comprehension", self.mind.summary())

    # ----------------------------------------------------------------- conversation
    def _answer(self, text: str) -> None:
        if parse_question(text) == "guess":
            if not observing(self, "guess", prefix="grid_"):
                self._say("guess_reply", intent="guess", guess=self._guess())
            return
        action = parse_grid_move(text)
        if action is not None:
            if self.finished:
                self._say(self._key("grid_session_over"), intent="move")
                return
            if self.mode == "watch":
                self.mode = "play"
                self.pending = None
                self.mind = GridMind(self.domain, backend=self.mind.filter.backend)  # a new player
                self.told.clear()
                self.last_warning = self.last_decision = None
                self._emit("observation", {"what": "mode", "mode": "play"})
                self._say("grid_took_over", intent="move")
            self._move(action, reply=True)
            return
        intent = questions.parser_for(self.domain).parse(text)
        # The full parser corrects typos ("whyy"); the shared patterns are the fallback.
        name = intent.name if intent.name != "unknown" else parse(text).name
        if name in REASON_QUESTIONS and observing(self, name, prefix="grid_"):
            return
        if name in questions.HANDLED:
            questions.answer(self, intent)
            return
        if name == "why":
            self._why()
        elif name == "where_are_you":
            self._say("grid_where_over" if self.finished else "grid_where", intent="where_are_you",
                      cell=self._cell(self.position), steps=self.steps_phrase(self.steps), score=self.points(self.score))
        elif name == "repeat":
            if self.last_line is None:
                self._say("repeat_nothing", intent="repeat")
            else:
                self._say("repeat", intent="repeat", remember=False, text=self.last_line)
        elif name == "help":
            self._say("help", intent="help", suggestions=self.suggestions(),
                      keys=phrase(self.templates, "grid_keys"))
        elif name == "quit":
            if not self.finished:
                self.outcome = "quit"
                self._emit("episode_end", {"outcome": "quit", "steps": self.steps, "return": self.score,
                                           "interruptions": self.interruptions})
            self._say("goodbye", intent="quit")
        elif name in ("yes", "no"):
            self._say("yes_no_nothing", intent=name)
        else:
            words = text.lower().split()
            if words and words[0] in ("go", "move", "walk", "head"):
                self._say("grid_unknown_move", intent="move")
            else:
                self._say("didnt_catch", intent="unknown", suggestions=self.suggestions())

    def _why(self) -> None:
        w = self.last_warning
        if w is None:
            questions.why_silent(self)
            return
        inter = w.intervention
        f = self.domain.factors[inter.correction.factor]
        c = inter.correction
        self._say("grid_why_warning_watch" if self.mode == "watch" else "grid_why_warning", intent="why",
                  factor=f.factor.name, p_missing=percent(inter.p_missing), value_estimate=self.points(c.value_estimate),
                  value_corrected=self.points(c.value_corrected), cost=f"{inter.cost:g}", benefit=f"{inter.benefit:.0f}")

    def suggestions(self) -> str:
        """What can be asked, with this grid's own reward names in the examples."""
        real = [f for f in self.domain.factors if not f.factor.imagined]
        return phrase(self.templates, self._key("grid_suggestions"), reward=real[0].factor.name if real else "")

    def question_predicates(self) -> PredicateSet:
        """The predicates SPEAR-IP describes the policy's state regions with (built once)."""
        if self._predicates is None:
            self._predicates = grid_predicates(self.domain, lambda key, **f: phrase(self.templates, key, **f),
                                               templates=spear_templates())
        return self._predicates

    def _guess(self) -> str:
        return guess_line(self.templates, self.mind.space, self.mind.posterior(), self.mind.filter.moves,
                          watch=self.mode == "watch", prefix="grid_")

    # ----------------------------------------------------------------- helpers
    def _key(self, key: str) -> str:
        """Intros, help and "the episode is over" promise only what the coach does in this condition."""
        return condition_key(self, key)

    def points(self, x: float) -> str:
        """``"1 point"``, ``"-1 point"``, ``"94 points"``, ``"2.5 points"`` (rounded to one decimal)."""
        n = round(float(x), 1)
        return count(self, "points", n) if n != -1 else phrase(self.templates, "count_points_one", n=n)

    def steps_phrase(self, x: float) -> str:
        """``"1 step"``, ``"6 steps"``, ``"6.4 steps"`` (an average over sampled rollouts)."""
        return count(self, "steps", round(float(x), 1))

    def _cell(self, cell: Cell) -> str:
        return phrase(self.templates, "grid_cell", row=cell[0] + 1, col=cell[1] + 1)

    def _dir(self, action: str) -> str:
        return phrase(self.templates, f"dir_{action}")

    def _say(self, key: str, *, intent: str | None = None, highlight=(), remember: bool = True, **fields: Any) -> None:
        u = self.templates.render(key, self._rng_talk, **fields)
        data: dict[str, Any] = {"text": u.text, "template": u.template}
        if intent is not None:
            data["intent"] = intent
        if highlight:
            data["highlight"] = [list(c) for c in highlight]
        self._emit("coach_utterance", data)
        if remember:
            self.last_line = u.text

