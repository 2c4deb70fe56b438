"""What the person types in two-rewards (a move, a question, the shared intents), and how the coach
names cells, directions, steps and points.

:class:`TwoRewardsTalk` is a part of :class:`~coachbot.scenarios.rare_games.two_rewards.TwoRewardsSession`;
the contrastive and policy questions are answered in
:mod:`~coachbot.scenarios.rare_games.two_rewards_questions`.
"""

from __future__ import annotations

from typing import Any

from coachbot.dialogue.templates import spear_templates
from coachbot.dialogue.intents import parse
from coachbot.dialogue.moves import parse_grid_move, parse_question
from coachbot.explain.predicates import PredicateSet
from coachbot.scenarios.rare_games import two_rewards_questions as questions
from coachbot.scenarios.answers import count
from coachbot.scenarios.rare_games.observing import REASON_QUESTIONS, condition_key, observing
from coachbot.scenarios.rare_games.words import guess_line, percent, phrase
from coachbot.sim.gridworld.coach import GridMind
from coachbot.sim.gridworld.domain import Cell
from coachbot.sim.gridworld.questions import grid_predicates


class TwoRewardsTalk:
    """The person's typed lines, and the phrases that name cells, directions, steps and points."""

    def _answer(self, text: str) -> None:
        if parse_question(text) == "guess":
            if not observing(self, "guess", prefix="grid_"):
                self.say("guess_reply", intent="guess", guess=self.guess())
            return
        action = parse_grid_move(text)
        if action is not None:
            if self.finished:
                self.say(self.key_for("grid_session_over"), intent="move")
                return
            if self.mode == "watch":
                self.mode = "play"
                self.pending = None
                self.mind = GridMind(self.domain, backend=self.mind.filter.backend)  # a new player
                self.told.clear()
                self.last_warning = self.last_decision = None
                self._emit("observation", {"what": "mode", "mode": "play"})
                self.say("grid_took_over", intent="move")
            self._move(action, reply=True)
            return
        intent = self.parser.parse(text)
        # The full parser corrects typos ("whyy"); the shared patterns are the fallback.
        name = intent.name if intent.name != "unknown" else parse(text).name
        if name in REASON_QUESTIONS and observing(self, name, prefix="grid_"):
            return
        if name in questions.HANDLED:
            questions.answer(self, intent)
            return
        if self._common(name):
            return
        words = text.lower().split()
        if words and words[0] in ("go", "move", "walk", "head"):
            self.say("grid_unknown_move", intent="move")
        else:
            self._didnt_catch()

    def help_line(self) -> tuple[str, dict[str, Any]]:
        return "help", {"suggestions": self.suggestions(), "keys": self.fixed("grid_keys")}

    def where(self) -> None:
        self.say("grid_where_over" if self.finished else "grid_where", intent="where_are_you",
                  cell=self.cell_words(self.position), steps=self.steps_phrase(self.steps), score=self.points(self.score))

    def why(self) -> None:
        w = self.last_warning
        if w is None:
            questions.why_silent(self)
            return
        inter = w.intervention
        f = self.domain.factors[inter.correction.factor]
        c = inter.correction
        self.say("grid_why_warning_watch" if self.mode == "watch" else "grid_why_warning", intent="why",
                  factor=f.factor.name, p_missing=percent(inter.p_missing), value_estimate=self.points(c.value_estimate),
                  value_corrected=self.points(c.value_corrected), cost=f"{inter.cost:g}", benefit=f"{inter.benefit:.0f}")

    def suggestions(self) -> str:
        """What can be asked, with this grid's own reward names in the examples."""
        real = [f for f in self.domain.factors if not f.factor.imagined]
        return phrase(self.templates, self.key_for("grid_suggestions"), reward=real[0].factor.name if real else "")

    def question_predicates(self) -> PredicateSet:
        """The predicates SPEAR-IP describes the policy's state regions with (built once)."""
        if self._predicates is None:
            self._predicates = grid_predicates(self.domain, lambda key, **f: phrase(self.templates, key, **f),
                                               templates=spear_templates())
        return self._predicates

    def guess(self) -> str:
        return guess_line(self.templates, self.mind.space, self.mind.posterior(), self.mind.filter.moves,
                          watch=self.mode == "watch", prefix="grid_")

    def key_for(self, key: str) -> str:
        """Intros, help and "the episode is over" promise only what the coach does in this condition."""
        return condition_key(self, key)

    def points(self, x: float) -> str:
        """``"1 point"``, ``"-1 point"``, ``"94 points"``, ``"2.5 points"`` (rounded to one decimal)."""
        n = round(float(x), 1)
        return count(self, "points", n) if n != -1 else phrase(self.templates, "count_points_one", n=n)

    def steps_phrase(self, x: float) -> str:
        """``"1 step"``, ``"6 steps"``, ``"6.4 steps"`` (an average over sampled rollouts)."""
        return count(self, "steps", round(float(x), 1))

    def cell_words(self, cell: Cell) -> str:
        return phrase(self.templates, "grid_cell", row=cell[0] + 1, col=cell[1] + 1)

    def dir_words(self, action: str) -> str:
        return phrase(self.templates, f"dir_{action}")
