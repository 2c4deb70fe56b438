"""Colour-Sudoku boards: the domain file format, its validating loader, the fill orders.

The format is documented at the top of ``domains/sudoku/thesis.toml``. A board is 6x6; row 1
(index 0) is the robot's nearest row, row 6 (index 5) the human's. Each player fills the three
rows nearest them, nearest row first, right to left *from their own seat*: the human (bottom)
goes from column 6 to column 1, the robot (top, facing the human) from column 1 to column 6. The
two middle rows are therefore filled last, where coordination matters most (thesis 3.1.4).

The loader refuses a board whose pre-placed blocks already break the row or adjacency rule, and
a board that cannot be completed, with a :class:`~coachbot.errors.DomainError` naming the file,
the line and what is wrong.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from coachbot.errors import DomainError
from coachbot.limits import MAX_STEPS
from coachbot.mind.factors import Factor
from coachbot.sim.rare_params import (
    RareDomain, Reader, line_of, load_domain, load_toml, parse_rare_tables, parse_scenario, table,
)
from coachbot.sim.sudoku.rules import (
    ADJ, EMPTY, RULE_FLAGS, SIZE, TRUE_RULES, Board, cell_of, first_violation,
)
from coachbot.sim.sudoku.solver import Solver

SCENARIO_ID = "sudoku"
DEFAULT_LETTERS = "ROYGBP"
DEFAULT_NAMES = ("red", "orange", "yellow", "green", "blue", "purple")
#: Factor kinds: the rule kinds of :mod:`~coachbot.sim.sudoku.rules`, ``completable`` (victory: the
#: board can still be finished under the rules one believes) and ``prefer_colour``.
FACTOR_KINDS = (*RULE_FLAGS, "completable", "prefer_colour")
REAL_KINDS = ("row_unique", "neighbours_distinct", "completable")
_TOP = {"scenario", "board", "colours", "play", "player", "belief", "costs", "coach", "factor", "compliance"}


@dataclass(frozen=True)
class SudokuFactor:
    """A reward factor of the colour Sudoku.

    Attributes:
        factor: Id, name, phrase, imagined (see :class:`~coachbot.mind.factors.Factor`).
        kind: One of :data:`FACTOR_KINDS`.
        weight: Reward scale: the penalty for breaking a rule, the reward for keeping the board
            completable, or the liking for a colour (negative: dislike).
        colour: The colour index of a ``prefer_colour`` factor, else -1.
    """

    factor: Factor
    kind: str
    weight: float
    colour: int = -1

    @property
    def flag(self) -> int:
        return RULE_FLAGS.get(self.kind, 0)


@dataclass(frozen=True)
class SudokuDomain(RareDomain):
    """A validated colour-Sudoku domain file."""

    factors: tuple[SudokuFactor, ...]
    board: Board
    letters: str
    colours: tuple[str, ...]
    robot_every: int
    max_beats: int



def human_order(board: Board) -> tuple[int, ...]:
    """The human's cells in play order: rows 6, 5, 4 (index 5, 4, 3), each from column 6 to 1; pre-placed skipped."""
    return tuple(r * SIZE + c for r in (5, 4, 3) for c in range(SIZE - 1, -1, -1) if board[r * SIZE + c] == EMPTY)


def robot_order(board: Board) -> tuple[int, ...]:
    """The robot's cells in play order: rows 1, 2, 3 (index 0, 1, 2), each from column 1 to 6 (its right to left)."""
    return tuple(r * SIZE + c for r in (0, 1, 2) for c in range(SIZE) if board[r * SIZE + c] == EMPTY)


def parse_sudoku(text: str, path: str = "<string>") -> SudokuDomain:
    """Parse and validate a colour-Sudoku domain file; raise :class:`DomainError` on any problem."""
    data = load_toml(text, path)
    extra = sorted(set(data) - _TOP)
    if extra:
        raise DomainError(path, f"unknown table(s) {extra}; expected some of {sorted(_TOP)}",
                          line=line_of(text, f"[{extra[0]}") or line_of(text, extra[0]), key=extra[0])
    text_fields = parse_scenario(data, path, text, SCENARIO_ID)

    col = Reader(text, path, table(data, "colours", path, text), "colours", {"letters", "names"})
    letters = col.string("letters", DEFAULT_LETTERS)
    if len(letters) != 6 or len(set(letters.upper())) != 6 or not letters.isalpha() or letters != letters.upper():
        col.fail("letters", f"expected six different upper-case letters, got {letters!r}")
    names = tuple(col.table.get("names", DEFAULT_NAMES))
    if len(names) != 6 or len(set(names)) != 6 or not all(isinstance(n, str) and n.strip() for n in names):
        col.fail("names", f"expected six different colour names, got {list(names)!r}")

    board = _parse_board(data, path, text, letters)
    play = Reader(text, path, table(data, "play", path, text), "play", {"robot_every", "max_beats"})
    robot_every = play.integer("robot_every", 2, low=1, high=MAX_STEPS)
    max_beats = play.integer("max_beats", 400, low=10, high=MAX_STEPS)

    factors = _parse_factors(data, path, text, names)
    return SudokuDomain(**text_fields, **parse_rare_tables(data, path, text, factors, failure_default=100.0),
                        board=board, letters=letters, colours=names, robot_every=robot_every, max_beats=max_beats)


def _parse_board(data, path: str, text: str, letters: str) -> Board:
    b = Reader(text, path, table(data, "board", path, text), "board", {"rows"})
    rows = b.table.get("rows")
    if not isinstance(rows, list) or len(rows) != SIZE or not all(isinstance(r, str) for r in rows):
        b.fail("rows", f"expected a list of {SIZE} strings of {SIZE} characters, got {rows!r}")
    first = line_of(text, "rows") or b.line or 1
    cells: list[int] = []
    for r, row in enumerate(rows):
        line = _row_line(text, row, first)
        if len(row) != SIZE:
            raise DomainError(path, f"row {r + 1} {row!r} has {len(row)} cells, expected {SIZE}", line=line,
                              key="board.rows")
        for c, ch in enumerate(row):
            if ch == ".":
                cells.append(EMPTY)
            elif ch in letters:
                cells.append(letters.index(ch))
            else:
                raise DomainError(path, f"row {r + 1}, column {c + 1}: {ch!r} is not '.' or one of {letters!r}",
                                  line=line, key="board.rows")
    board = tuple(cells)
    bad = first_violation(board, TRUE_RULES)
    if bad is not None:
        flag, i, j = bad
        (r1, c1), (r2, c2) = cell_of(i), cell_of(j)
        rule = "the row rule (a colour twice in a row)" if flag != ADJ else "the adjacency rule (a colour touching itself)"
        raise DomainError(path, f"pre-placed blocks at row {r1 + 1}, column {c1 + 1} and row {r2 + 1}, column {c2 + 1}"
                                f" break {rule}", line=_row_line(text, rows[r2], first), key="board.rows")
    ok = Solver().completable(board, TRUE_RULES)
    if ok is None:
        raise DomainError(path, "the solver could not decide within its budget whether this board can be completed",
                          line=first, key="board.rows")
    if not ok:
        raise DomainError(path, "this board cannot be completed: no way of filling the empty cells keeps every row "
                                "free of repeats and every block away from its own colour", line=first, key="board.rows")
    return board


def _row_line(text: str, row: str, start: int) -> int:
    return line_of(text, f'"{row}"', start - 1) or start


def _parse_factors(data, path: str, text: str, names: tuple[str, ...]) -> tuple[SudokuFactor, ...]:
    raw = data.get("factor", [])
    if not isinstance(raw, list):
        raise DomainError(path, "factors must be written as [[factor]] tables", line=line_of(text, "factor"), key="factor")
    out: list[SudokuFactor] = []
    starts = [i for i, l in enumerate(text.splitlines()) if l.strip() == "[[factor]]"]
    seen: set[str] = set()
    for n, t in enumerate(raw):
        line = starts[n] + 1 if n < len(starts) else None
        r = Reader(text, path, t, f"factor[{n}]", {"id", "kind", "weight", "name", "phrase", "imagined", "colour"},
                   line=line)
        fid = r.string("id")
        if fid in seen:
            r.fail("id", f"duplicate factor id {fid!r}")
        seen.add(fid)
        kind = r.string("kind", choices=FACTOR_KINDS)
        imagined = r.boolean("imagined", False)
        if not imagined and kind not in REAL_KINDS:
            r.fail("kind", f"{kind!r} is not a rule of this game; only {list(REAL_KINDS)} can be real "
                           f"(add imagined = true for a rule a player only believes in)")
        colour = -1
        if kind == "prefer_colour":
            cname = r.string("colour")
            if cname not in names:
                r.fail("colour", f"expected one of {list(names)}, got {cname!r}")
            colour = names.index(cname)
        elif "colour" in t:
            r.fail("colour", "only prefer_colour factors take a colour")
        weight = r.number("weight", 10.0)
        if kind != "prefer_colour" and weight <= 0:
            r.fail("weight", f"a rule or victory weight must be positive, got {weight!r}")
        out.append(SudokuFactor(Factor(fid, r.string("name"), r.string("phrase"), imagined), kind, weight, colour))
    if len(out) > 12:
        raise DomainError(path, f"at most 12 factors (4,096 hypotheses), got {len(out)}", key="factor")
    if sum(f.kind == "completable" for f in out) > 1:
        raise DomainError(path, "at most one completable (victory) factor", key="factor")
    return tuple(out)


def load_sudoku(path: str | Path) -> SudokuDomain:
    return load_domain(path, parse_sudoku)
