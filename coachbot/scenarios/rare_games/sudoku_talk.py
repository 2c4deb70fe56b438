"""What the person types in Sudoku (a placement, a question, the shared intents), and how the coach
names colours, squares and rows.

:class:`SudokuTalk` is a part of :class:`~coachbot.scenarios.rare_games.sudoku.SudokuSession`;
the contrastive and policy questions are answered in :mod:`~coachbot.scenarios.rare_games.sudoku_questions`.
"""

from __future__ import annotations

from coachbot.dialogue.intents import parse
from coachbot.dialogue.moves import (
    MoveError,
    SudokuMove,
    parse_question,
    parse_sudoku_move,
)
from coachbot.scenarios.rare_games import sudoku_questions as questions
from coachbot.scenarios.rare_games.observing import REASON_QUESTIONS, condition_key, observing
from coachbot.scenarios.rare_games.words import guess_line, percent, phrase
from coachbot.sim.sudoku.coach import SudokuMind
from coachbot.sim.sudoku.rules import EMPTY, cell_of


class SudokuTalk:
    """The person's typed lines, and the phrases that name colours, squares and rows."""

    def _answer(self, text: str) -> None:
        if parse_question(text) == "guess":
            if not observing(self, "guess"):
                self.say("guess_reply", intent="guess", guess=self.guess())
            return
        move = parse_sudoku_move(text, self.domain.colours, self.domain.letters)
        if isinstance(move, MoveError):
            if move.reason == "no_colour":
                self.say("which_colour", intent="move", colours=self.colours_words())
            else:
                self.say("unknown_colour", intent="move", word=move.word, colours=self.colours_words(),
                          n=len(self.domain.colours))
            return
        if move is not None:
            self._typed_move(move)
            return
        intent = self.parser.parse(text)
        # The full parser corrects typos ("whyy"); the shared patterns are the fallback.
        name = intent.name if intent.name != "unknown" else parse(text).name
        if name in REASON_QUESTIONS and observing(self, name):
            return
        if name in questions.HANDLED:
            questions.answer(self, intent)
            return
        if not self._common(name):
            self._didnt_catch()

    def suggestions(self) -> str:
        return self.fixed(self.key_for("suggestions"))

    def _typed_move(self, move: SudokuMove) -> None:
        game = self.game
        if self.finished:
            self.say(self.key_for("game_over"), intent="move", outcome=phrase(self.templates, f"outcome_{game.outcome}"))
            return
        if self.mode == "watch":
            self.mode = "play"
            self._emit("observation", {"what": "mode", "mode": "play"})
            # A new player: what the coach learned about the simulated one does not carry over.
            self.mind = SudokuMind(self.domain, self.solver, backend=self.mind.filter.backend)
            self.excluded.clear()
            self.last_warning, self.warning_rule, self.last_said, self.last_decision = None, None, "none", None
            nxt = self.cell_words(game.human_cell) if game.human_cell is not None else phrase(self.templates, "row_6")
            if game.staged is not None:  # the simulated player's block goes back; it is not a move of yours
                colour = game.staged
                game.staged, self.pending = None, None
                self.say("took_over_returned", intent="move", colour=self.colour_words(colour), cell=nxt)
            else:
                self.say("took_over", intent="move", cell=nxt)
            self._emit_belief()
        index = game.human_cell
        if move.kind != "wait" and index is None:
            self.say("rows_full", intent="move")
            return
        if move.cell is not None and index is not None and move.cell != cell_of(index):
            self.say("wrong_cell", intent="move", cell=self.cell_words(index))
            return
        if move.kind in ("stage", "stage_place") and game.staged is not None:
            self.say("already_staged", intent="move", colour=self.colour_words(game.staged))
            return
        if move.kind in ("place", "return") and game.staged is None:
            self.say("no_staged", intent="move", colours=self.colours_words())
            return
        self._beat_play(move)

    def why(self) -> None:
        if self.last_said == "halt" and self.halt is not None:
            self.say("why_halt", intent="why", reason=self.reason(self.halt))
            return
        w = self.last_warning
        if self.last_said == "warning" and w is not None and self.warning_rule is not None:
            inter = w.intervention
            factor, p_missing = self.warning_rule
            self.say(self.watch_key("why_warning"), intent="why",
                      factor=self.domain.factors[factor].factor.name, p_missing=percent(p_missing),
                      reason=self.reason(w.breakage), failure=f"{self.domain.costs.failure:g}",
                      cost=f"{inter.cost:g}", benefit=f"{inter.benefit:.0f}")
            return
        questions.why_silent(self)

    def guess(self) -> str:
        return guess_line(self.templates, self.mind.space, self.mind.posterior(), self.mind.filter.moves,
                          watch=self.mode == "watch")

    def where(self) -> None:
        game = self.game
        placed = sum(1 for v in game.board if v != EMPTY)
        empty = game.board.count(EMPTY)
        if self.finished:
            self.say("where_over", intent="where_are_you", outcome=phrase(self.templates, f"outcome_{game.outcome}"),
                      placed=placed, empty=empty)
            return
        robot = (phrase(self.templates, "where_robot", cell=self.cell_words(game.robot_cell)) if game.robot_cell is not None
                 else phrase(self.templates, "where_robot_done"))
        if game.human_cell is None:
            self.say(self.watch_key("where_done"), intent="where_are_you", robot=robot, empty=empty)
        else:
            self.say(self.watch_key("where"), intent="where_are_you", cell=self.cell_words(game.human_cell), robot=robot,
                      placed=placed, empty=empty)

    def key_for(self, key: str) -> str:
        """Intros, help and "the game is over" promise only what the coach does in this condition."""
        return condition_key(self, key)

    def watch_key(self, key: str) -> str:
        """``key_watch`` while you watch the simulated player (its rows, not yours), when there is one."""
        return f"{key}_watch" if self.mode == "watch" and self.templates.has(f"{key}_watch") else key

    def colour_words(self, c: int) -> str:
        return self.domain.colours[c]

    def colours_words(self) -> str:
        return ", ".join(self.domain.colours)

    def cell_words(self, index_or_cell) -> str:
        r, c = cell_of(index_or_cell) if isinstance(index_or_cell, int) else index_or_cell
        return phrase(self.templates, "cell", row=r + 1, col=c + 1)

    def _row(self, r: int, watcher: bool = False) -> str:
        # Said to someone watching, the bottom rows are the simulated player's, not theirs.
        key = f"row_{r + 1}"
        watch = f"{key}_watch"
        return phrase(self.templates, watch if watcher and self.templates.has(watch) else key)
