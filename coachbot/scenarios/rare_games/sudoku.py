"""The colour-Sudoku session (thesis 3.1.4): play, or watch a simulated player, with a RARE coach.

The human's side is played either by you (typed moves as ``say`` turns: "stage red", "place",
"return") or by a simulated player who lacks one rule (``tick`` turns); the first typed move
takes over from the simulated player. The robot fills its three rows concurrently. Every staged
block is evidence for the coach's belief over what the player knows; when a staged block would
make the board impossible to finish, the coach interrupts according to the condition:

- ``justification`` (default): names the failure and the constraint that would break;
- ``control``: names the failure only;
- ``none``: never interrupts (the robot halts the game when it becomes unsolvable).

In the two control conditions the coach keeps its reasoning to itself: every question about its
reasons (why, why not, what if, when do you, what do you think I know) gets "I'm only observing"
(``why_control`` / ``why_none``), so nothing it says reveals the justification it would have given.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from coachbot.dialogue.intents import parse
from coachbot.dialogue.moves import (
    MoveError,
    SudokuMove,
    parse_question,
    parse_sudoku_move,
)
from coachbot.dialogue.templates import Templates, load_templates
from coachbot.errors import CoachbotError
from coachbot.scenarios.rare_games import sudoku_questions as questions
from coachbot.session.events import Event
from coachbot.scenarios.rare_games.observing import REASON_QUESTIONS, condition_key, observing
from coachbot.scenarios.conversation import Conversation
from coachbot.scenarios.rare_games.words import compliance_appendix, guess_line, percent, phrase
from coachbot.sim.rare_params import (
    CONDITIONS,
    Compliance,
    load_compliance,
    simulated_comprehension,
)
from coachbot.sim.sudoku.board import SudokuDomain
from coachbot.sim.sudoku.coach import StagingDecision, SudokuMind
from coachbot.sim.sudoku.explain import Breakage, explain_failure
from coachbot.sim.sudoku.game import Placement, SudokuGame
from coachbot.sim.sudoku.player import SimulatedPlayer
from coachbot.sim.sudoku.rules import EMPTY, Board, cell_of
from coachbot.sim.sudoku.solver import Solver

#: The first is the default.
SUDOKU_CONDITIONS = ("justification", "control", "none")
assert set(SUDOKU_CONDITIONS) == set(CONDITIONS)
_WARN_KEY = {"row_unique": "warn_row", "neighbours_distinct": "warn_adjacency", "completable": "warn_victory"}
#: The rule a direct break violates (a block that dooms the board only later breaks "victory").
_BROKEN_KIND = {"row": "row_unique", "adjacent": "neighbours_distinct"}


@dataclass(frozen=True)
class SudokuView:
    """A snapshot for the world view: the board, who placed what, the staged block, the belief."""

    name: str
    board: Board
    fixed: frozenset[int]
    robot_cells: frozenset[int]
    human_cell: int | None
    robot_cell: int | None
    staged: int | None
    warned: bool
    letters: str
    colours: tuple[str, ...]
    mode: str
    beat: int
    outcome: str | None
    belief: dict
    condition: str


class SudokuSession(Conversation):
    """One colour-Sudoku game with a RARE coach. See the module docstring."""

    scenario = "sudoku"
    capability = "rare"

    def __init__(self, domain: SudokuDomain, *, seed: int, condition: str = "justification",
                 templates: Templates | None = None, backend: str = "pomegranate"):
        super().__init__(domain, seed=seed, condition=condition, conditions=SUDOKU_CONDITIONS,
                         templates=templates or load_templates("common", "rare", "sudoku"))
        self.compliance: Compliance = domain.compliance or load_compliance()
        self._rng_player, self._rng_robot, self._rng_talk = np.random.default_rng(self.seed).spawn(3)
        self.solver = Solver()
        self.game = SudokuGame(domain, self.solver)
        self.mind = SudokuMind(domain, self.solver, backend=backend)
        # Modules a front end may import in the background before the first move needs them.
        self.warm_modules: tuple[str, ...] = ("pomegranate.hmm",) if backend == "pomegranate" else ()
        self.player = SimulatedPlayer(self._simulated_comprehension(), self.compliance, self._rng_player)
        self.mode = "watch"
        self.excluded: set[int] = set()
        self.pending: StagingDecision | None = None  # a warning about the block now staged
        self.last_warning: StagingDecision | None = None
        self.warning_rule: tuple[int, float] | None = None  # (factor, P(missing)) the warning was about
        self.halt: Breakage | None = None
        self.last_said = "none"  # "warning" or "halt": what "why?" is about
        self.last_decision: dict[str, Any] | None = None  # the last speak-or-not decision, for "why (not)?"
        self.decisions = 0  # staged blocks the coach decided about
        self.doomed_seen = 0  # of them, blocks that would have made the board unfinishable
        self.completions = None  # (board, its completions), for "what if" (see sudoku_questions)
        self.interruptions = 0
        self._ended = False

    def _simulated_comprehension(self) -> int:
        d = self.domain
        return simulated_comprehension(d.space, d.factors, d.player, self._rng_player)

    # ----------------------------------------------------------------- driver interface
    def source_appendix(self) -> str:
        return compliance_appendix(self.domain, self.compliance)

    @property
    def finished(self) -> bool:
        return self.game.finished

    def start(self) -> list[Event]:
        if self._started:
            raise CoachbotError("session already started")
        self._started = True
        self._emit("session_started", {"scenario": self.scenario, "domain": self.domain.name, "seed": self.seed,
                                       "condition": self.condition, "mode": self.mode})
        self._emit("observation", {"what": "simulated_player", "knows": list(self.domain.space.ids(self.player.comprehension))})
        self.say(self.key_for("intro_watch"), board=self.domain.name)
        self._emit_belief()
        return self._flush()

    def _on_tick(self) -> None:
        if self.finished:
            self.say(self.key_for("session_over"))
        elif self.mode == "watch":
            self._beat_watch()
        else:
            self._beat_play(SudokuMove("wait"), quiet=True)

    def _on_say(self, text: str) -> None:
        self._answer(text)

    def view(self) -> SudokuView:
        fixed = frozenset(i for i, v in enumerate(self.domain.board) if v != EMPTY)
        robot = frozenset(p.index for p in self.game.placements if p.by == "robot")
        return SudokuView(self.domain.name, self.game.board, fixed, robot, self.game.human_cell, self.game.robot_cell,
                          self.game.staged, self.pending is not None, self.domain.letters, self.domain.colours,
                          self.mode, self.game.beat, self.game.outcome, self.mind.summary(), self.condition)

    # ----------------------------------------------------------------- the beats
    def _beat_watch(self) -> None:
        game = self.game
        game.advance()
        index = game.human_cell
        if index is not None:
            if game.staged is None:
                colour = self.player.choose(self.mind.policies, game.board, index, frozenset(self.excluded))
                self._stage(colour)
            elif self.pending is not None:
                factor = self.pending.intervention.correction.factor
                heeds, learned = self.player.react(self.condition, factor if self.condition == "justification" else None)
                self._emit("observation", {"what": "reaction", "heeds": heeds, "learned": learned})
                colour = game.staged
                if heeds:
                    self._return_block()
                    self.say("sim_returns", colour=self.colour_words(colour))
                else:
                    self.say("sim_ignores", colour=self.colour_words(colour))
                    self.place()
            else:
                self.place()
        self._robot_phase()

    def _beat_play(self, move: SudokuMove, *, quiet: bool = False) -> None:
        game = self.game
        game.advance()
        if move.kind == "stage":
            self._stage(move.colour)
            if self.pending is None:
                self.say("staged", colour=self.colour_words(move.colour), cell=self.cell_words(game.human_cell))
        elif move.kind == "stage_place":
            self._stage(move.colour)
            if self.pending is None:
                self.place(reply=True)
        elif move.kind == "place":
            self.place(reply=True)
        elif move.kind == "return":
            colour = self._return_block()
            self.say("returned", colour=self.colour_words(colour))
        elif not quiet:
            self.say("waited")
        self._robot_phase()

    def _stage(self, colour: int) -> None:
        game = self.game
        index = game.human_cell
        assert index is not None
        game.stage(colour)
        self._emit("observation", {"what": "staged", "colour": self.colour_words(colour), "cell": list(cell_of(index)),
                                   "by": "player" if self.mode == "play" else "simulated_player"})
        self.mind.observe_stage(game.board, index, colour, frozenset(self.excluded))
        self._emit_belief()
        self._coach_decides()

    def _return_block(self) -> int:
        colour = self.game.return_block()
        if self.pending is not None:
            self.excluded.add(colour)  # warned about and put back: not picked again for this cell
        self.pending = None
        return colour

    def place(self, *, reply: bool = False) -> None:
        game = self.game
        placed = game.place()
        self.pending = None
        self.excluded.clear()
        self._emit_step(placed)
        if game.outcome == "unsolvable":
            self.halt = explain_failure(placed_board(game.board, placed.index), placed.index, placed.colour)
            self.last_said = "halt"
        elif reply:
            nxt = game.human_cell
            if nxt is None:
                self.say("placed", colour=self.colour_words(placed.colour), cell=self.cell_words(placed.index))
            else:
                self.say("placed_next", colour=self.colour_words(placed.colour), cell=self.cell_words(placed.index),
                          next=self.cell_words(nxt))
        self._check_end()

    def _robot_phase(self) -> None:
        game = self.game
        if not game.finished and game.robot_due():
            placed = game.robot_move(self._rng_robot)
            if placed is not None:
                self._emit_step(placed)
                if game.staged is not None and self.pending is None and not game.finished:
                    self._coach_decides()  # the robot's block may have changed what the staged one does
        if not game.finished and game.beat >= self.domain.max_beats:
            game.outcome = "timeout"
        self._check_end()

    def _check_end(self) -> None:
        game = self.game
        if not game.finished or self._ended:
            return
        self._ended = True
        self._emit("episode_end", {"outcome": game.outcome, "steps": game.beat,
                                   "return": 1.0 if game.outcome == "solved" else 0.0,
                                   "moves": game.human_placed, "interruptions": self.interruptions,
                                   "returns": game.returns})
        if game.outcome == "solved":
            self.say("solved", beats=game.beat)
        elif game.outcome == "unsolvable":
            self.say("halt")
        else:
            self.say("timed_out", beats=game.beat, empty=game.board.count(EMPTY))

    # ----------------------------------------------------------------- the coach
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

    # ----------------------------------------------------------------- conversation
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
        intent = questions.parser_for(self.domain).parse(text)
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

    def _end_by_quit(self) -> None:
        self.game.outcome = "quit"
        self._ended = True
        self._emit("episode_end", {"outcome": "quit", "steps": self.game.beat, "return": 0.0,
                                   "moves": self.game.human_placed, "interruptions": self.interruptions,
                                   "returns": self.game.returns})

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

    # ----------------------------------------------------------------- helpers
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

    def _emit_step(self, p: Placement) -> None:
        self._emit("world_step", {"position": list(p.cell), "action": f"place {self.colour_words(p.colour)}",
                                  "reward": 0.0, "step": self.game.beat, "by": p.by})



def placed_board(board: Board, index: int) -> Board:
    """The board just before the block at ``index`` was placed."""
    return board[:index] + (EMPTY,) + board[index + 1:]
