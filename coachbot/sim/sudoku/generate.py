"""Random colour-Sudoku boards that are solvable by construction.

A board is made by drawing a random complete solution (a depth-first search that tries the
colours in a random order) and keeping ``clues`` of its blocks as the pre-placed ones. Since the
kept blocks agree with a full solution, the board can always be completed; the loader checks it
again anyway. Pre-placed blocks are drawn preferring the two middle rows, where they restrict
the coordination the most (the thesis chose its board "to minimize the reachable states").
"""

from __future__ import annotations

import numpy as np

from coachbot.sim.sudoku.board import DEFAULT_LETTERS
from coachbot.sim.sudoku.rules import BITS, EMPTY, N_CELLS, PEERS, SIZE, TRUE_RULES, Board, allowed


def random_solution(rng: np.random.Generator, flags: int = TRUE_RULES, board: Board | None = None) -> Board:
    """A uniformly-ordered depth-first completion of ``board`` (empty by default) under ``flags``.

    Example:
        >>> sol = random_solution(np.random.default_rng(0))
        >>> len(sol), min(sol) >= 0
        (36, True)
    """
    cells = list(board if board is not None else (EMPTY,) * N_CELLS)

    def search() -> bool:
        best, best_mask, best_n = -1, 0, 99
        for i in range(N_CELLS):
            if cells[i] == EMPTY:
                m = allowed(tuple(cells), i, flags)
                n = len(BITS[m])
                if n == 0:
                    return False
                if n < best_n:
                    best, best_mask, best_n = i, m, n
        if best < 0:
            return True
        for colour in rng.permutation(BITS[best_mask]).tolist():
            cells[best] = colour
            if search():
                return True
        cells[best] = EMPTY
        return False

    if not search():
        raise ValueError("board has no completion")
    assert all(cells[p] != cells[i] for i in range(N_CELLS) for p in PEERS[flags][i])
    return tuple(cells)


def generate_board(rng: np.random.Generator, *, clues: int = 8, middle_share: float = 0.5) -> Board:
    """A board with ``clues`` pre-placed blocks taken from a random solution.

    Args:
        rng: The only source of randomness.
        clues: How many blocks to pre-place (0-36).
        middle_share: The fraction of them placed in the two middle rows (rows 3 and 4).
    """
    if not 0 <= clues <= N_CELLS:
        raise ValueError(f"clues must be in [0, {N_CELLS}], got {clues!r}")
    solution = random_solution(rng)
    middle = [i for i in range(N_CELLS) if i // SIZE in (2, 3)]
    outer = [i for i in range(N_CELLS) if i // SIZE not in (2, 3)]
    n_mid = min(len(middle), int(round(clues * middle_share)))
    chosen = set(rng.choice(middle, n_mid, replace=False).tolist())
    chosen |= set(rng.choice(outer, clues - n_mid, replace=False).tolist())
    return tuple(solution[i] if i in chosen else EMPTY for i in range(N_CELLS))


def board_rows(board: Board, letters: str = DEFAULT_LETTERS) -> list[str]:
    """The ``rows`` strings of a domain file for ``board``."""
    return ["".join("." if board[r * SIZE + c] == EMPTY else letters[board[r * SIZE + c]] for c in range(SIZE))
            for r in range(SIZE)]
