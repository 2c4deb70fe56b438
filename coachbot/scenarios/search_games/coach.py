"""The search coach of Algorithm 7: after each recommendation it decides by VOI whether to justify the
change (Chapter 6), which of the four justification types to give, and says it; "why?" answers
from the decision it recorded.

:class:`VOICoach` is a part of :class:`~coachbot.scenarios.search_games.session.SearchGameSession`:
it reads the session's world, domain, recommendation and VOI parameters, and keeps the state of
its decisions (``assessment``, ``justification``, the counts).
"""

from __future__ import annotations

import math

from coachbot.explain.justify import (
    POLICY_TYPES,
    Justification,
    build,
    choose,
)
from coachbot.explain.voi import assess
from coachbot.search.belief import mean_entropy
from coachbot.search.mars import Recommendation, rollout_to_goal
from coachbot.scenarios.search_games.questions import pct as _pct


def _apart(a: float, b: float, digits: int) -> tuple[str, str] | None:
    """``a`` and ``b`` to ``digits`` decimals, or one more if that is what tells them apart; None
    if neither does (a difference too small to be worth a number).

    Example:
        >>> _apart(4.0, 3.96, 1), _apart(4.0, 3.999, 1), _apart(12.2, 11.6, 0)
        (('4.00', '3.96'), None, ('12.2', '11.6'))
    """
    for places in (digits, digits + 1):
        x, y = f"{a:.{places}f}", f"{b:.{places}f}"
        if x != y:
            return x, y
    return None


class VOICoach:
    """Recommend, decide whether to justify the change (VOI), and say the justification."""

    def _recommend(self, rec: Recommendation, first: bool = False) -> None:
        w = self.world
        if not first and self.expected is not None:
            self._decide_justification(rec)
        self.rec = rec
        self._emit("recommendation", {"path": [list(w.map.cell_of(s)) for s in rec.path], "actions": list(rec.actions),
                                      "goal": list(w.map.cell_of(rec.goal)) if rec.goal is not None else None,
                                      "goal_prob": round(rec.goal_prob, 4), "value": round(rec.value, 4),
                                      "shown": self.shows_suggestion})  # false: logged for analysis, never on screen
        self._guide(rec)
        # Line 9 of Algorithm 7: the human has now received this recommendation.
        self.expected = rec
        self.expected_pmf = w.pmf.copy()

    def _expected_path(self) -> tuple[list[int], bool]:
        """psi-hat: the human's expected policy (the last recommendation) rolled out from where they are now."""
        old, w = self.expected, self.world
        assert old is not None
        if old.policy is None:
            return list(old.path), old.goal is not None
        states, _, reached = rollout_to_goal(w.map.succ, old.policy, w.human, self.domain.planner.max_path)
        return states, reached

    def _decide_justification(self, new: Recommendation) -> None:
        w, old = self.world, self.expected
        assert old is not None and self.expected_pmf is not None
        old_states, old_reached = self._expected_path()
        e_human = float(old.values[w.human]) if old.values is not None else old.value
        cells = w.map.cells
        human_cell = cells[w.human]
        a = assess(new.value, e_human, cells[list(new.path)], cells[old_states], human_cell, self.played, self.voi)
        mode = self.justification_mode()
        kind = None
        if mode == "none":
            speak, reason = False, "condition_none"
        elif not self.shows_suggestion:  # no suggestion on screen, so no change of one to justify
            speak, reason = False, "condition_map_only"
        else:
            speak, reason = a.justify, a.reason
        if speak:
            if mode == "auto":
                kind = choose(self.competence_ratio, self.domain.chooser)
                self.kind_reason = "competence"
            else:
                kind = mode
                self.kind_reason = "condition"
        self.assessment = a
        self.decision_count += 1
        self.justified_count += bool(speak and kind is not None)
        self.voi_count += bool(a.voi)
        numbers = a.to_data()
        numbers.update(kind=kind, competence=round(self.competence_ratio, 4) if math.isfinite(self.competence_ratio)
                       else None, hit_rate=round(self.competence.hit_rate(self.domain.chooser), 4))
        self._emit("decision", {"speak": speak, "reason": reason, "numbers": numbers})
        if not speak or kind is None:
            return
        old_goal_state = old_states[-1] if old_reached else None
        old_goal = w.map.cell_of(old_goal_state) if old_goal_state is not None else None
        new_goal = w.map.cell_of(new.goal) if new.goal is not None else None
        prev = self.expected_pmf
        j = build(kind, old_path=[w.map.cell_of(s) for s in old_states], new_path=[w.map.cell_of(s) for s in new.path],
                  old_goal=old_goal, new_goal=new_goal,
                  old_goal_then=float(prev[old_goal_state]) if old_goal_state is not None else 0.0,
                  old_goal_now=float(w.pmf[old_goal_state]) if old_goal_state is not None else 0.0,
                  new_goal_then=float(prev[new.goal]) if new.goal is not None else 0.0,
                  new_goal_now=float(new.goal_prob), found=w.found,
                  turns_left=self.domain.max_turns - self.played, mean_entropy=mean_entropy(w.pmf),
                  goals_left=w.goals_left)
        self.justification = j
        self.justification_turn = self.turn
        self._justified_from = prev  # the heatmap the old recommendation was made from, for the view
        self._emit("justification", j.to_data())
        self._say_justification(j)

    def justification_mode(self) -> str:
        """``auto`` (the chooser), ``none``, or a fixed justification type."""
        return "auto"

    def _say_justification(self, j: Justification) -> None:
        n = j.numbers
        words = dict(target=self.target_word, targets=self.targets_word, goal=self.goal)
        # The figures are said to as many decimals as tell them apart; when none do (both capped at
        # the targets still hidden, say), the line says so and gives the decision's own D instead.
        d = f"{self.assessment.d:.2f}" if self.assessment is not None else "0.00"
        if j.kind == "global_policy":
            apart = _apart(n["new"], n["old"], 1)
            if apart is None:
                self.say("justify_global_policy_even", new=f"{n['new']:.1f}", D=d, **words)
            else:
                self.say("justify_global_policy", new=apart[0], old=apart[1], **words)
        elif j.kind == "local_policy":
            if n["new"] is None:
                self.say("justify_local_policy_new_never", old=f"{n['old'] or 0:.0f}", **words)
            elif n["old"] is None:
                self.say("justify_local_policy_old_never", new=f"{n['new']:.0f}", **words)
            elif (apart := _apart(n["new"], n["old"], 0)) is None:
                self.say("justify_local_policy_even", new=f"{n['new']:.0f}", D=d, **words)
            else:
                self.say("justify_local_policy", new=apart[0], old=apart[1], **words)
        else:
            self.say(f"justify_{j.kind}", old_then=_pct(n["old_then"]), old_now=_pct(n["old_now"]),
                      new_then=_pct(n["new_then"]), new_now=_pct(n["new_now"]), **words)

    def why(self) -> None:
        rec = self.rec
        if rec is not None and rec.goal is not None and not self.finished and self.no_better_than_average(rec):
            key = "why_recommend_average_arrow" if self.guidance() == "arrow" else "why_recommend_average"
            self.say(key, intent="why", goal=self.goal, p=_pct(rec.goal_prob),
                      targets=self.targets_word)
        elif rec is not None and rec.goal is not None and not self.finished:
            # Arrow guidance shows no chances: the one given here is said as the coach's own reason.
            self.say("why_recommend_arrow" if self.guidance() == "arrow" else "why_recommend", intent="why", goal=self.goal,
                      **self.spoken(rec.goal), p=_pct(rec.goal_prob), target=self.target_word)
        elif not self.finished:
            self.say("why_recommend_none", intent="why")
        self.why_justification()

    def why_justification(self, intent: str = "why", didnt: bool = False) -> None:
        """Why the last change of suggestion was (or was not) justified, from the decision's V(J), C(J)."""
        a = self.assessment
        if a is None:
            self.say("why_start", intent=intent)
            return
        nums = dict(V=f"{a.v:.2f}", C=f"{a.cost:.2f}", D=f"{a.d:.2f}", T=f"{a.t:.2f}")
        mode = self.justification_mode()
        schedule = {"always": "every turn", "every": f"every {self.voi.every} turns", "voi": "by value of information"}
        if mode == "none":
            self.say("why_condition_none", intent=intent, **nums)
        elif a.justify and self.justification_turn >= 0 and self.justification is not None:
            kind = self.justification.kind.replace("_", " ")
            # The plain line says what the explanation did; the type's name is for "details".
            how = self.fixed(f"kind_{self.justification.kind}", targets=self.targets_word, target=self.target_word)
            if didnt:
                self.say("why_didnt_already", intent=intent, kind=kind, how=how, **nums)
            elif self.kind_reason == "condition":
                self.say("why_justified_fixed", intent=intent, kind=kind, how=how, **nums)
            elif a.strategy != "voi":
                self.say("why_strategy", intent=intent, schedule=schedule[a.strategy], **nums)
            else:
                ratio = self.competence_ratio
                level = "high" if self.justification.kind in POLICY_TYPES else "low"
                self.say("why_justified", intent=intent, kind=kind, how=how, level=level,
                          competence="unbounded" if not math.isfinite(ratio) else f"{ratio:.1f}", **nums)
        elif a.strategy == "voi":
            # T = 0: the new path is the one the human already expected; there was no change to explain.
            self.say("why_not_justified_same" if a.t == 0 else "why_not_justified", intent=intent, **nums)
        else:
            self.say("why_not_strategy", intent=intent, schedule=schedule[a.strategy], **nums)
