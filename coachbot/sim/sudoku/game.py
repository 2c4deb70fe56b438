"""The concurrent colour-Sudoku game: the board, staging, the expert robot, and how games end.

Time runs in *beats*. In every beat the human may do one thing (stage a colour in the staging
area, place the staged block, or return it to the supply) and, every ``robot_every`` beats, the
robot places its next block: the two play concurrently, not in turns (thesis 3.1.4). Blocks on
the board are final. The robot is an expert: it only places colours after which the board can
still be completed (it asks the solver), choosing among them at random. When the human places a
block after which the board cannot be completed, the robot halts the game (outcome
``unsolvable``); when the board is full, it is ``solved``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from coachbot.sim.sudoku.board import SudokuDomain, human_order, robot_order
from coachbot.sim.sudoku.rules import EMPTY, TRUE_RULES, Board, cell_of, place
from coachbot.sim.sudoku.solver import Solver


@dataclass(frozen=True)
class Placement:
    """A block put on the board."""

    by: str  # "human" or "robot"
    index: int
    colour: int
    beat: int

    @property
    def cell(self) -> tuple[int, int]:
        return cell_of(self.index)


@dataclass
class SudokuGame:
    """Mutable game state; every change goes through a method. See the module docstring."""

    domain: SudokuDomain
    solver: Solver = field(default_factory=Solver)
    board: Board = ()
    beat: int = 0
    staged: int | None = None
    outcome: str | None = None
    placements: list[Placement] = field(default_factory=list)
    human_placed: int = 0
    returns: int = 0
    undecided: int = 0  # solver queries that ran out of budget (treated as "can still be finished")

    def __post_init__(self) -> None:
        if not self.board:
            self.board = self.domain.board
        self._human = list(human_order(self.domain.board))
        self._robot = list(robot_order(self.domain.board))

    # ------------------------------------------------------------------ whose turn where
    @property
    def human_cell(self) -> int | None:
        """The cell the human fills next, or None when their rows are full."""
        return next((i for i in self._human if self.board[i] == EMPTY), None)

    @property
    def robot_cell(self) -> int | None:
        return next((i for i in self._robot if self.board[i] == EMPTY), None)

    @property
    def finished(self) -> bool:
        return self.outcome is not None

    def robot_due(self) -> bool:
        return self.beat % self.domain.robot_every == 0 and self.robot_cell is not None

    # ------------------------------------------------------------------ actions
    def advance(self) -> None:
        self.beat += 1

    def stage(self, colour: int) -> None:
        if self.finished or self.human_cell is None:
            raise ValueError("nothing left to stage for")
        if self.staged is not None:
            raise ValueError("a block is already staged")
        self.staged = int(colour)

    def return_block(self) -> int:
        if self.staged is None:
            raise ValueError("nothing is staged")
        colour, self.staged = self.staged, None
        self.returns += 1
        return colour

    def place(self) -> Placement:
        """Place the staged block in the human's next cell; the game ends if that dooms it."""
        if self.staged is None or self.human_cell is None:
            raise ValueError("nothing is staged")
        index, colour = self.human_cell, self.staged
        self.staged = None
        placed = self._put("human", index, colour)
        self.human_placed += 1
        ok = self.solver.completable(self.board, TRUE_RULES)
        if ok is None:
            self.undecided += 1
        if ok is False:
            self.outcome = "unsolvable"
        elif EMPTY not in self.board:
            self.outcome = "solved"
        return placed

    def robot_move(self, rng: np.random.Generator) -> Placement | None:
        """The robot's next block: a colour after which the board can still be completed."""
        index = self.robot_cell
        if self.finished or index is None:
            return None
        good = []
        for x in range(6):
            ok = self.solver.completable_after(self.board, index, x, TRUE_RULES)
            if ok is None:
                self.undecided += 1
            if ok:
                good.append(x)
        if not good:  # only if the board was already doomed, which ends the game first
            return None
        colour = good[int(rng.integers(len(good)))]
        placed = self._put("robot", index, colour)
        if EMPTY not in self.board:
            self.outcome = "solved"
        return placed

    def _put(self, by: str, index: int, colour: int) -> Placement:
        self.board = place(self.board, index, colour)
        p = Placement(by, index, colour, self.beat)
        self.placements.append(p)
        return p
