"""Why a placement dooms the board: the constraint that would break, for the coach's justification.

A direct break is immediate: the colour is already in the row, or touches itself. Otherwise the
placement is legal but the board can no longer be finished; the reason is found by constraint
propagation from the new board (fill every cell that has one colour left, and every colour a row
can put in only one place) until a contradiction shows up:

- ``no_room``: a row still needs a colour, but none of its free cells can take it;
- ``stuck_cell``: a free cell can take no colour at all;
- ``deep``: propagation alone finds no contradiction (only search shows there is no completion).

The forced placements leading to the contradiction are kept, so the coach can say what follows.
"""

from __future__ import annotations

from dataclasses import dataclass

from coachbot.sim.sudoku.rules import (
    ADJ, BITS, EMPTY, FULL, ROW, ROWS, TRUE_RULES, Board, allowed, cell_of, conflicts, place,
)


@dataclass(frozen=True)
class Breakage:
    """What goes wrong when ``colour`` is placed at ``cell``.

    Attributes:
        kind: ``row``, ``adjacent``, ``no_room``, ``stuck_cell`` or ``deep``.
        cell: The (row, col) of the placement.
        colour: The colour placed.
        other: The clashing block for ``row`` / ``adjacent``.
        row: The row that runs out of room (``no_room``) or holds the stuck cell.
        need: The colour that row cannot fit (``no_room``).
        target: The stuck cell (``stuck_cell``).
        repeat: For ``stuck_cell``: a colour the stuck cell could take without touching its own
            colour, were it not already in the row ("the row would need a second red").
        forced: Placements propagation made before the contradiction, as (row, col, colour).
    """

    kind: str
    cell: tuple[int, int]
    colour: int
    other: tuple[int, int] | None = None
    row: int | None = None
    need: int | None = None
    target: tuple[int, int] | None = None
    repeat: int | None = None
    forced: tuple[tuple[int, int, int], ...] = ()

    @property
    def rule(self) -> str:
        """The factor kind this breakage is about: the row rule, adjacency, or finishing the board."""
        return {"row": "row_unique", "adjacent": "neighbours_distinct"}.get(self.kind, "completable")

    def to_data(self) -> dict:
        d = {"kind": self.kind, "cell": list(self.cell), "colour": self.colour}
        for k in ("other", "target"):
            v = getattr(self, k)
            if v is not None:
                d[k] = list(v)
        if self.row is not None:
            d["row"] = self.row
        if self.need is not None:
            d["need"] = self.need
        if self.repeat is not None:
            d["repeat"] = self.repeat
        if self.forced:
            d["forced"] = [list(f) for f in self.forced]
        return d


def explain_failure(board: Board, index: int, colour: int) -> Breakage:
    """Explain why placing ``colour`` at ``index`` breaks or dooms the board (true rules).

    Example:
        >>> b = (0,) + (-1,) * 35
        >>> explain_failure(b, 2, 0).kind, explain_failure(b, 7, 0).kind
        ('row', 'adjacent')
    """
    cell = cell_of(index)
    clash = conflicts(board, index, colour, TRUE_RULES)
    for flag, peer in clash:
        if flag == ROW:
            return Breakage("row", cell, colour, other=cell_of(peer))
    for flag, peer in clash:
        if flag == ADJ:
            return Breakage("adjacent", cell, colour, other=cell_of(peer))
    cells = list(place(board, index, colour))
    forced: list[tuple[int, int, int]] = []
    for _ in range(64):
        found = _contradiction(cells)
        if found is not None:
            kind, row, need, target, repeat = found
            return Breakage(kind, cell, colour, row=row, need=need, target=target, repeat=repeat,
                            forced=tuple(forced))
        step = _forced_step(cells)
        if step is None:
            break
        i, x = step
        cells[i] = x
        forced.append((*cell_of(i), x))
    return Breakage("deep", cell, colour, forced=tuple(forced))


def _contradiction(cells: list[int]):
    board = tuple(cells)
    for i, v in enumerate(cells):
        if v == EMPTY and allowed(board, i, TRUE_RULES) == 0:
            by_touch = allowed(board, i, ADJ)
            return "stuck_cell", i // 6, None, cell_of(i), (BITS[by_touch][0] if by_touch else None)
    for r, row in enumerate(ROWS):
        used, room = 0, 0
        for i in row:
            if cells[i] >= 0:
                used |= 1 << cells[i]
            else:
                room |= allowed(board, i, TRUE_RULES)
        missing = FULL & ~used & ~room
        if missing:
            return "no_room", r, BITS[missing][0], None, None
    return None


def _forced_step(cells: list[int]):
    board = tuple(cells)
    for i, v in enumerate(cells):
        if v == EMPTY:
            m = allowed(board, i, TRUE_RULES)
            if len(BITS[m]) == 1:
                return i, BITS[m][0]
    for row in ROWS:
        used = 0
        for i in row:
            if cells[i] >= 0:
                used |= 1 << cells[i]
        for x in BITS[FULL & ~used]:
            spots = [i for i in row if cells[i] == EMPTY and allowed(board, i, TRUE_RULES) >> x & 1]
            if len(spots) == 1:
                return spots[0], x
    return None

