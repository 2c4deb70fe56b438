"""What the person types in navigation, fire-rescue and cleaning, and the coach's answer to "why?".

:class:`SpearTaskTalk` is a part of :class:`~coachbot.scenarios.reward_tasks.session.SpearTaskSession`:
"why?" is answered from the last decision's recorded numbers (the cover, the returns; for a silence,
the plan); the contrastive and policy questions are answered in
:mod:`~coachbot.scenarios.reward_tasks.questions`.
"""

from __future__ import annotations

from coachbot.scenarios.reward_tasks.coach import SpearDecision
from coachbot.scenarios import answers
from coachbot.scenarios.reward_tasks import questions


class SpearTaskTalk:
    """The person's typed lines, and "why?" from the recorded decision."""

    def _answer(self, text: str) -> None:
        intent = self.parser.parse(text)
        if intent.name in questions.HANDLED:
            questions.answer(self, intent)
        elif not self._common(intent.name):
            self._didnt_catch()

    def where(self) -> None:
        assert self.agent is not None
        key, fields = self.where_line(self.agent)
        self.say(key, intent="where_are_you", **fields)

    def why(self, intent: str = "why") -> None:
        if self.silent:  # the control condition: what it would have said stays in the log only
            self.say("why_observing", intent=intent)
            return
        last = self.last_update
        if last is not None and last.update is not None:
            n = last.numbers
            returns = n["rollout_returns"]
            if last.update.style == "C1":
                key = "why_raw"
            elif n["crossing_step"] is None and self.templates.has("why_risk"):
                key = "why_risk"  # stochastic: the most likely route is fine, too many others are not
            else:
                key = f"why_{n['sign']}"
            cross = n["crossing_step"]
            self.say(key, intent=intent, crossing_step=cross, crossing_steps=self.steps(cross or 0),
                      threshold=f"{n['threshold']:g}",
                      crossing_return=f"{returns[0]:g}", worst=f"{min(returns):g}", rollouts=len(returns),
                      risky=n["risky_rollouts"], dnf=self.said_dnf(last), plan_return=f"{n['plan_return']:g}",
                      after_return=f"{n['after_return']:g}", best_return=f"{n['best_return']:g}",
                      targets=answers.count(self, self.raw_unit, n["targets"]), claimed=n["claimed"],
                      cover=self._cover_clause(last))
            return
        decision = self.decision
        if decision is None:
            self.say("why_quiet_stuck", intent=intent, plan_return="?", threshold="?", crossing_steps="?")
            return
        n = decision.numbers
        fields = dict(plan_return=f"{n['plan_return']:g}", steps=self.steps(n["plan_steps"]),
                      threshold=f"{n['threshold']:g}", lowest=f"{n.get('lowest', n['plan_return']):g}",
                      crossing_steps=self.steps(n["crossing_step"] or 0))
        if decision.reason == "plan_ok":
            self.say("why_quiet", intent=intent, **fields)
        else:
            self.say("why_quiet_stuck", intent=intent, **fields)

    def _cover_clause(self, decision: SpearDecision) -> str:
        """The SPEAR cover behind an update, in figures: its style, case, predicates, objective, errors."""
        n, update = decision.numbers, decision.update
        assert update is not None
        objective = n.get("objective")
        return self.fixed("why_cover", style=update.style, case=n["case"],
                          predicates=answers.count(self, "predicates", len(update.predicates)),
                          objective="?" if objective is None else f"{objective:g}",
                          over=answers.count(self, self.unit, update.overstatement),
                          under=answers.count(self, self.unit, update.understatement))

    def suggestions(self) -> str:
        """What can be asked, with this domain's own names in the examples."""
        return self.fixed("suggestions", example=self.example())

    def steps(self, n: int) -> str:
        """"1 step", "4 steps"."""
        return self.fixed("spear_steps_one") if n == 1 else self.fixed("spear_steps", n=n)

    def join(self, items: list[str]) -> str:
        """"a", "a and b", "a, b and c"."""
        if len(items) <= 1:
            return "".join(items)
        return ", ".join(items[:-1]) + " " + self.fixed("spear_and") + " " + items[-1]
