"""The colour Sudoku's rules as bit masks: who constrains whom, and which placements break a rule.

The board is 6x6 with six colours. It is a flat tuple of 36 ints, ``r * 6 + c``, with ``-1`` for
an empty cell and ``0..5`` for a colour. A *rule set* is an int of flags: the real rules are
:data:`ROW` (each colour once per row) and :data:`ADJ` (no block touches its own colour, diagonals
included, i.e. 8-neighbours); :data:`COL` and :data:`KNIGHT` are rules that do not exist in the
game but that a player may imagine (thesis 3.1.3's "beyond the thesis": imagined factors).

Every rule here says "these two cells may not hold the same colour", so one rule set is just a
peer list per cell, precomputed once for all 16 combinations.
"""

from __future__ import annotations

SIZE = 6
N_CELLS = SIZE * SIZE
N_COLOURS = 6
EMPTY = -1
FULL = (1 << N_COLOURS) - 1

ROW, ADJ, COL, KNIGHT = 1, 2, 4, 8
#: The game's real rules.
TRUE_RULES = ROW | ADJ
#: Rule kinds by name, as written in domain files.
RULE_FLAGS = {"row_unique": ROW, "neighbours_distinct": ADJ, "column_unique": COL, "knight_distinct": KNIGHT}
RULE_NAMES = {v: k for k, v in RULE_FLAGS.items()}

Board = tuple[int, ...]
Cell = tuple[int, int]

POPCOUNT = tuple(bin(m).count("1") for m in range(FULL + 1))
BITS = tuple(tuple(c for c in range(N_COLOURS) if m >> c & 1) for m in range(FULL + 1))


def cell_index(cell: Cell) -> int:
    return cell[0] * SIZE + cell[1]


def cell_of(index: int) -> Cell:
    return divmod(index, SIZE)


def _related(a: int, b: int, flag: int) -> bool:
    (ra, ca), (rb, cb) = cell_of(a), cell_of(b)
    if a == b:
        return False
    if flag == ROW:
        return ra == rb
    if flag == COL:
        return ca == cb
    if flag == ADJ:
        return abs(ra - rb) <= 1 and abs(ca - cb) <= 1
    if flag == KNIGHT:
        return {abs(ra - rb), abs(ca - cb)} == {1, 2}
    raise ValueError(f"unknown rule flag {flag!r}")


def _peers_for(flags: int) -> tuple[tuple[int, ...], ...]:
    out = []
    for a in range(N_CELLS):
        out.append(tuple(b for b in range(N_CELLS)
                         if any(flags & f and _related(a, b, f) for f in (ROW, ADJ, COL, KNIGHT))))
    return tuple(out)


#: PEERS[flags][cell]: the cells that may not share ``cell``'s colour under rule set ``flags``.
PEERS: tuple[tuple[tuple[int, ...], ...], ...] = tuple(_peers_for(f) for f in range(16))
#: ROWS[r]: the cell indices of row r, left to right.
ROWS = tuple(tuple(r * SIZE + c for c in range(SIZE)) for r in range(SIZE))


def allowed(board: Board, index: int, flags: int) -> int:
    """Bit mask of the colours ``index`` may take given its placed peers under ``flags``.

    Example:
        >>> b = (0,) + (EMPTY,) * 35
        >>> BITS[allowed(b, 1, ROW)]  # colour 0 is taken in row 0
        (1, 2, 3, 4, 5)
    """
    mask = FULL
    for p in PEERS[flags][index]:
        v = board[p]
        if v >= 0:
            mask &= ~(1 << v)
    return mask


def conflicts(board: Board, index: int, colour: int, flags: int) -> list[tuple[int, int]]:
    """The (rule flag, peer cell) pairs that placing ``colour`` at ``index`` would break, rule by rule."""
    out = []
    for flag in (ROW, ADJ, COL, KNIGHT):
        if not flags & flag:
            continue
        for p in PEERS[flag][index]:
            if board[p] == colour:
                out.append((flag, p))
    return out


def consistent(board: Board, flags: int) -> bool:
    """True when no two placed blocks break a rule of ``flags``."""
    for i, v in enumerate(board):
        if v >= 0 and any(board[p] == v for p in PEERS[flags][i]):
            return False
    return True


def first_violation(board: Board, flags: int) -> tuple[int, int, int] | None:
    """The first (flag, cell, peer) where two placed blocks break a rule, scanning row-major; else None."""
    for i, v in enumerate(board):
        if v < 0:
            continue
        for flag in (ROW, ADJ, COL, KNIGHT):
            if flags & flag:
                for p in PEERS[flag][i]:
                    if p > i and board[p] == v:
                        return flag, i, p
    return None


def place(board: Board, index: int, colour: int) -> Board:
    return board[:index] + (colour,) + board[index + 1:]
