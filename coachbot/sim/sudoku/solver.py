"""Can a partial colour-Sudoku board still be completed? A small exact solver (the robot is an expert).

Depth-first search over the empty cells with bit-mask domains: always branch on the cell with
the fewest colours left (a cell with none fails at once), and, when the row rule is on, check that
every colour a row still needs has a free cell that can take it (each row of six cells with six
distinct colours holds every colour exactly once, so a colour with nowhere to go is a dead end).
6x6 boards are decided in well under a millisecond to a few milliseconds.

The search is exact but bounded by a node budget; a board it cannot decide within the budget
gives ``None`` ("unknown"), which callers treat explicitly rather than guessing.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from coachbot.sim.sudoku.rules import (
    BITS, EMPTY, FULL, PEERS, POPCOUNT, ROW, ROWS, Board, allowed, consistent,
)

#: Default search budget (nodes). Boards met in play need a few hundred at most.
DEFAULT_BUDGET = 200_000


class _OutOfBudget(Exception):
    pass


def _search(cells: list[int], flags: int, state: list[int]) -> bool:
    peers = PEERS[flags]
    state[0] -= 1
    if state[0] < 0:
        raise _OutOfBudget
    best, best_mask, best_n = -1, 0, 99
    for i in range(36):
        if cells[i] != EMPTY:
            continue
        mask = FULL
        for p in peers[i]:
            v = cells[p]
            if v >= 0:
                mask &= ~(1 << v)
        n = POPCOUNT[mask]
        if n == 0:
            return False
        if n < best_n:
            best, best_mask, best_n = i, mask, n
            if n == 1:
                break
    if best < 0:
        return True  # no empty cell left: a completion
    if flags & ROW and not _rows_have_room(cells, peers):
        return False
    for colour in BITS[best_mask]:
        cells[best] = colour
        if _search(cells, flags, state):
            return True
    cells[best] = EMPTY
    return False


def _rows_have_room(cells: list[int], peers) -> bool:
    """Every colour a row still needs can go in one of its free cells."""
    for row in ROWS:
        used, room = 0, 0
        for i in row:
            v = cells[i]
            if v >= 0:
                used |= 1 << v
                continue
            mask = FULL
            for p in peers[i]:
                w = cells[p]
                if w >= 0:
                    mask &= ~(1 << w)
            room |= mask
        if (FULL & ~used) & ~room:
            return False
    return True


def solve(board: Board, flags: int, *, budget: int = DEFAULT_BUDGET) -> Board | None | bool:
    """Return one completion of ``board`` under rule set ``flags``, ``False`` if there is none, ``None`` if unknown.

    Example:
        >>> from coachbot.sim.sudoku.rules import TRUE_RULES
        >>> full = solve((-1,) * 36, TRUE_RULES)
        >>> sorted(full[:6])  # a row holds each colour once
        [0, 1, 2, 3, 4, 5]
    """
    if not consistent(board, flags):
        return False
    cells = list(board)
    state = [budget]
    try:
        found = _search(cells, flags, state)
    except _OutOfBudget:
        return None
    return tuple(cells) if found else False


@dataclass
class Solver:
    """Completability with a cache keyed by (board, rule set); one per game or per simulated study.

    Attributes:
        budget: Search budget per query.
        calls: Queries answered (cache hits included); ``searches``: those that ran a search.
    """

    budget: int = DEFAULT_BUDGET
    calls: int = 0
    searches: int = 0
    _cache: dict[tuple[Board, int], bool | None] = field(default_factory=dict, repr=False)

    def completable(self, board: Board, flags: int) -> bool | None:
        """True if ``board`` can be completed under ``flags``, False if not, None if undecided.

        With no rules at all every board can be completed.
        """
        self.calls += 1
        if flags == 0:
            return True
        key = (board, flags)
        hit = self._cache.get(key, 0)
        if hit != 0:
            return hit  # type: ignore[return-value]
        self.searches += 1
        result = solve(board, flags, budget=self.budget)
        answer = None if result is None else result is not False
        if len(self._cache) > 200_000:
            self._cache.clear()
        self._cache[key] = answer
        return answer

    def completable_after(self, board: Board, index: int, colour: int, flags: int) -> bool | None:
        """Completability after placing ``colour`` at ``index`` (a direct rule break is a quick False)."""
        if flags and not allowed(board, index, flags) >> colour & 1:
            self.calls += 1
            return False
        return self.completable(board[:index] + (colour,) + board[index + 1:], flags)
