"""Checking a hypothetical placement against the rules and the board's completions, for "what if ...?".

"What if I put blue in row 2, column 3?" is answered without touching the game: would the block
break a rule at once (the colour already in the row, or touching itself), and if not, can the
board still be finished, and in how many of the ways to finish the board does that cell hold that
colour. Completions are counted exactly by depth-first search up to a cap. Pure computation.

Example:
    >>> from coachbot.sim.sudoku.rules import EMPTY
    >>> board = (0,) + (EMPTY,) * 35                 # red in the top-left corner
    >>> check_placement(board, 1, 0).breaks          # red next to it: same row, and touching
    (('row_unique', (0, 0)), ('neighbours_distinct', (0, 0)))
"""

from __future__ import annotations

from dataclasses import dataclass

from coachbot.sim.sudoku.explain import Breakage, explain_failure
from coachbot.sim.sudoku.rules import (
    BITS,
    EMPTY,
    FULL,
    N_COLOURS,
    PEERS,
    POPCOUNT,
    RULE_NAMES,
    TRUE_RULES,
    Board,
    cell_of,
    conflicts,
    place,
)

#: Completions are counted up to this many (a board with more says "more than ...").
COUNT_CAP = 100_000
#: Search nodes one count may visit before it gives up (the count is then a lower bound).
COUNT_BUDGET = 2_000_000


@dataclass(frozen=True)
class Completions:
    """How many ways the board can be finished (``exact`` False: at least ``count``)."""

    count: int
    exact: bool


@dataclass(frozen=True)
class PlacementCheck:
    """A hypothetical placement of ``colour`` at ``cell`` judged against the true rules.

    Attributes:
        occupied: The colour already in the cell (the placement is then impossible), else None.
        breaks: The rules broken at once, as (factor kind, the clashing block's cell).
        before: Completions of the board as it is.
        after: Completions with the block placed (0 when it breaks a rule).
        breakage: Why the board can no longer be finished, when it cannot.
    """

    cell: tuple[int, int]
    colour: int
    occupied: int | None
    breaks: tuple[tuple[str, tuple[int, int]], ...]
    before: Completions
    after: Completions
    breakage: Breakage | None

    @property
    def legal(self) -> bool:
        return self.occupied is None and not self.breaks

    def to_data(self) -> dict:
        return {"cell": list(self.cell), "colour": self.colour, "occupied": self.occupied,
                "breaks": [[k, list(c)] for k, c in self.breaks],
                "completions_before": self.before.count, "before_exact": self.before.exact,
                "completions_after": self.after.count, "after_exact": self.after.exact,
                "breakage": None if self.breakage is None else self.breakage.to_data()}


def count_completions(board: Board, flags: int = TRUE_RULES, *, cap: int = COUNT_CAP,
                      budget: int = COUNT_BUDGET) -> Completions:
    """Count the completions of ``board`` under ``flags``, up to ``cap`` (exact when below it).

    Example:
        >>> from coachbot.sim.sudoku.rules import ROW
        >>> full = tuple(c for r in range(6) for c in range(6))   # every row red..purple
        >>> count_completions(full[:-1] + (EMPTY,), ROW)
        Completions(count=1, exact=True)
    """
    peers = PEERS[flags]
    cells = list(board)
    state = {"n": 0, "budget": budget}

    def search() -> bool:  # True: stop (cap or budget reached)
        state["budget"] -= 1
        if state["budget"] < 0:
            return True
        best, best_mask, best_n = -1, 0, 99
        for i in range(len(cells)):
            if cells[i] != EMPTY:
                continue
            mask = FULL
            for p in peers[i]:
                if cells[p] >= 0:
                    mask &= ~(1 << cells[p])
            n = POPCOUNT[mask]
            if n == 0:
                return False
            if n < best_n:
                best, best_mask, best_n = i, mask, n
        if best < 0:
            state["n"] += 1
            return state["n"] >= cap
        for colour in BITS[best_mask]:
            cells[best] = colour
            if search():
                cells[best] = EMPTY
                return True
        cells[best] = EMPTY
        return False

    stopped = search()
    return Completions(state["n"], not stopped)


def check_placement(board: Board, index: int, colour: int, *, before: Completions | None = None) -> PlacementCheck:
    """Judge placing ``colour`` at ``index`` (see :class:`PlacementCheck`); the board is not changed.

    ``before``: the board's completions if already counted (they depend on the board only).
    """
    if not 0 <= colour < N_COLOURS:
        raise ValueError(f"colour must be 0..{N_COLOURS - 1}, got {colour!r}")
    cell = cell_of(index)
    before = count_completions(board) if before is None else before
    if board[index] != EMPTY:
        return PlacementCheck(cell, colour, board[index], (), before, Completions(0, True), None)
    breaks = tuple((RULE_NAMES[flag], cell_of(peer)) for flag, peer in conflicts(board, index, colour, TRUE_RULES))
    if breaks:
        return PlacementCheck(cell, colour, None, breaks, before, Completions(0, True),
                              explain_failure(board, index, colour))
    after = count_completions(place(board, index, colour))
    doomed = after.count == 0 and after.exact
    return PlacementCheck(cell, colour, None, (), before, after,
                          explain_failure(board, index, colour) if doomed else None)


def safe_colours(board: Board, index: int) -> tuple[int, ...]:
    """The colours ``index`` can take with the board still finishable (the robot's choices there)."""
    from coachbot.sim.sudoku.solver import solve

    return tuple(c for c in range(N_COLOURS) if board[index] == EMPTY
                 and not conflicts(board, index, c, TRUE_RULES) and solve(place(board, index, c), TRUE_RULES))
