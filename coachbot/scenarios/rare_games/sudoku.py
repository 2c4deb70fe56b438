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

import numpy as np

from coachbot.dialogue.moves import (
    SudokuMove,
)
from coachbot.dialogue.templates import Templates, load_templates
from coachbot.scenarios.rare_games.game import RareGame
from coachbot.scenarios.rare_games.sudoku_coach import SudokuCoach
from coachbot.scenarios.rare_games.sudoku_talk import SudokuTalk
from coachbot.session.events import Event
from coachbot.sim.sudoku.board import SudokuDomain
from coachbot.sim.sudoku.coach import StagingDecision, SudokuMind
from coachbot.sim.sudoku.explain import Breakage, explain_failure
from coachbot.sim.sudoku.game import Placement, SudokuGame
from coachbot.sim.sudoku.player import SimulatedPlayer
from coachbot.sim.sudoku.rules import EMPTY, Board, cell_of
from coachbot.sim.sudoku.solver import Solver

#: The first is the default.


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


class SudokuSession(SudokuTalk, SudokuCoach, RareGame):
    """One colour-Sudoku game with a RARE coach. See the module docstring."""

    scenario = "sudoku"

    def __init__(self, domain: SudokuDomain, *, seed: int, condition: str = "justification",
                 templates: Templates | None = None, backend: str = "pomegranate"):
        super().__init__(domain, seed=seed, condition=condition, backend=backend,
                         templates=templates or load_templates("common", "rare", "sudoku"))
        self._rng_player, self._rng_robot, self._rng_talk = np.random.default_rng(self.seed).spawn(3)
        self.solver = Solver()
        self.game = SudokuGame(domain, self.solver)
        self.mind = SudokuMind(domain, self.solver, backend=backend)
        self.player = SimulatedPlayer(self.simulated_comprehension(self._rng_player), self.compliance, self._rng_player)
        self.mode = "watch"
        self.excluded: set[int] = set()
        self.pending: StagingDecision | None = None  # a warning about the block now staged
        self.last_warning: StagingDecision | None = None
        self.warning_rule: tuple[int, float] | None = None  # (factor, P(missing)) the warning was about
        self.halt: Breakage | None = None
        self.last_said = "none"  # "warning" or "halt": what "why?" is about
        self.decisions = 0  # staged blocks the coach decided about
        self.doomed_seen = 0  # of them, blocks that would have made the board unfinishable
        self.completions = None  # (board, its completions), for "what if" (see sudoku_questions)
        self._ended = False

    # ----------------------------------------------------------------- driver interface
    @property
    def finished(self) -> bool:
        return self.game.finished

    def start(self) -> list[Event]:
        self._begin(mode=self.mode)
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

    # ----------------------------------------------------------------- conversation

    def _end_by_quit(self) -> None:
        self.game.outcome = "quit"
        self._ended = True
        self._emit("episode_end", {"outcome": "quit", "steps": self.game.beat, "return": 0.0,
                                   "moves": self.game.human_placed, "interruptions": self.interruptions,
                                   "returns": self.game.returns})

    # ----------------------------------------------------------------- helpers

    def _emit_step(self, p: Placement) -> None:
        self._emit("world_step", {"position": list(p.cell), "action": f"place {self.colour_words(p.colour)}",
                                  "reward": 0.0, "step": self.game.beat, "by": p.by})



def placed_board(board: Board, index: int) -> Board:
    """The board just before the block at ``index`` was placed."""
    return board[:index] + (EMPTY,) + board[index + 1:]
