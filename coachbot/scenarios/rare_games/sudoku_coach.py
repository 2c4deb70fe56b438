"""The Sudoku coach's decision (RARE, Algorithm 1): whether the block the player has staged is worth
a warning, which rule is at stake, and the warning's words.

:class:`SudokuCoach` is a part of :class:`~coachbot.scenarios.rare_games.sudoku.SudokuSession`: it
reads the game, the mind (the RARE-HMM belief) and the condition, and records its decisions.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from coachbot.scenarios.rare_games.words import phrase
from coachbot.sim.sudoku.coach import StagingDecision
from coachbot.sim.sudoku.explain import Breakage
from coachbot.sim.sudoku.rules import cell_of


_WARN_KEY = {"row_unique": "warn_row", "neighbours_distinct": "warn_adjacency", "completable": "warn_victory"}


#: The rule a direct break violates (a block that dooms the board only later breaks "victory").
_BROKEN_KIND = {"row": "row_unique", "adjacent": "neighbours_distinct"}


class SudokuCoach:
    """Decide at each staged block whether to warn, and say the warning and its reason."""

    def _coach_decides(self) -> None:
        game = self.game
        index, staged = game.human_cell, game.staged
        assert index is not None and staged is not None
        d = self.mind.decide(game.board, index, staged, frozenset(self.excluded))
        inter = d.intervention
        speak = inter.speak and self.condition != "none"
        reason = "condition_none" if inter.speak and not speak else inter.reason
        factor = inter.correction.factor
        data: dict[str, Any] = {"speak": speak, "reason": reason,
                                "numbers": {**inter.numbers(), "doomed": d.doomed, "colour": self.colour_words(staged),
                                            "cell": list(cell_of(index))}}
        if factor is not None:
            data["factor"] = self.domain.factors[factor].factor.id
        posterior = self.mind.posterior()
        if d.breakage is not None:
            data["breakage"] = d.breakage.to_data()
        rule = self._rule_at_stake(d, posterior)
        if rule is not None:
            data["rule"] = {"factor": self.domain.factors[rule[0]].factor.id, "p_missing": round(rule[1], 4)}
        self._emit("decision", data)
        self.decisions += 1
        self.doomed_seen += bool(d.doomed)
        self.last_decision = {"decision": d, "speak": speak, "reason": reason, "posterior": posterior,
                              "colour": self.colour_words(staged), "cell": index}
        if not speak:
            return
        self.interruptions += 1
        self.pending = self.last_warning = d
        self.warning_rule = rule
        self.last_said = "warning"
        colour = self.colour_words(staged)
        highlight = [cell_of(index)]
        if self.condition == "control":
            self.say("warn_control", colour=colour, highlight=highlight)
            return
        f = self.domain.factors[factor]
        reason_text = self.reason(d.breakage, watcher=False)  # said to the player, whoever plays
        if self.domain.phrasing == "algorithm1":
            self.say("algorithm1", highlight=highlight, action=phrase(self.templates, "action_place", colour=colour,
                                                                        cell=self.cell_words(index)),
                      state=self.cell_words(index), reward=f.factor.name)
        else:
            key = _WARN_KEY[f.kind]
            if key == "warn_victory" and d.breakage is not None and d.breakage.kind in ("row", "adjacent"):
                key = "warn_victory_direct"  # not "fits for now": it breaks a rule at once
            self.say(key, highlight=highlight, colour=colour, reason=reason_text, phrase=f.factor.phrase)
        self.mind.explained(factor)
        self._emit_belief()

    def _rule_at_stake(self, d: StagingDecision, posterior) -> tuple[int, float] | None:
        """The factor a doomed staged block is about, with P(the player lacks it) under ``posterior``.

        A direct break names the rule it breaks (the row or the adjacency rule), whichever factor
        Algorithm 1 chose to correct; a block that only dooms the board later is about the
        correction's factor (victory, or a rule the propagation runs into)."""
        if not d.doomed:
            return None
        kind = _BROKEN_KIND.get(d.breakage.kind) if d.breakage is not None else None
        factor = next((i for i, f in enumerate(self.domain.factors) if f.kind == kind), None)
        if factor is None:
            factor = d.intervention.correction.factor
        if factor is None:
            return None
        hs = np.arange(len(posterior))
        return factor, float(posterior[(hs >> factor & 1) == 0].sum())

    def reason(self, b: Breakage | None, *, watcher: bool | None = None) -> str:
        """Why the board breaks, in words. ``watcher``: said to someone watching the simulated player
        (its rows are "the player's"); by default, whenever the session is in watch mode."""
        t = self.templates
        watcher = self.mode == "watch" if watcher is None else watcher
        if b is None:
            return phrase(t, "reason_deep")
        if b.kind == "row":
            return phrase(t, "reason_row", row=self._row(b.other[0], watcher), colour=self.colour_words(b.colour),
                          other=self.cell_words(b.other))
        if b.kind == "adjacent":
            return phrase(t, "reason_adjacent", colour=self.colour_words(b.colour), other=self.cell_words(b.other))
        if b.kind == "no_room":
            return phrase(t, "reason_no_room", row=self._row(b.row, watcher), need=self.colour_words(b.need))
        if b.kind == "stuck_cell" and b.repeat is not None:
            return phrase(t, "reason_stuck_repeat", row=self._row(b.row, watcher), repeat=self.colour_words(b.repeat))
        if b.kind == "stuck_cell":
            return phrase(t, "reason_stuck", target=self.cell_words(b.target))
        return phrase(t, "reason_deep")

    def _emit_belief(self) -> None:
        self._emit("comprehension", self.mind.summary())
