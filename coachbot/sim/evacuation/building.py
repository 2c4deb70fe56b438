"""Evacuation buildings: the domain file format, its validating loader and the Building type.

A building is a TOML file (the format is documented at the top of
``domains/evacuation/tutorial.toml``): a character map of walls, floor, exits, fires and the
start, an optional overlay that names regions ("the kitchen", "the north hallway") for the
coach's language, and the reward, dynamics and coach parameters of thesis section 3.2.5.1.

Everything is validated. Each problem raises :class:`~coachbot.errors.DomainError` naming the
file, the 1-based line where it can be found, the dotted key, and what was expected.

Cells are ``(row, col)`` tuples counted from 0 at the top-left of the map, the same convention
as the ``at = [row, col]`` keys in the file.
"""

from __future__ import annotations

import difflib
import math
import re
import tomllib
from collections import deque
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from coachbot.errors import DomainError, read_text
from coachbot.limits import MAX_EPISODES, MAX_EXPLORATION_STEPS, MAX_MAP_SIDE, MAX_STEPS
from coachbot.sim.domain_file import Dynamics
from coachbot.sim.domain_text import DomainText, key_line, key_lines

Cell = tuple[int, int]  # (row, col)

WALL, FLOOR, EXIT, FIRE, START = "#", ".", "E", "F", "S"
TERRAIN_CHARS = (WALL, FLOOR, EXIT, FIRE, START)
#: Overlay characters that mark "no region".
OVERLAY_NONE = (".", "#", " ")
#: Characters that can key a region: one ASCII letter or digit.
REGION_KEY_CHARS = "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789"
REGION_KINDS = ("room", "hallway", "area")
SCENARIO_ID = "evacuation"
_ID_RE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_\-]*$")


@dataclass(frozen=True)
class Place:
    """A place the coach can name: a region or an exit.

    Attributes:
        id: Unique id, e.g. ``"kitchen"``, ``"front"``.
        phrase: How to say it in a sentence, e.g. ``"the kitchen"``, ``"the front door"``.
    """

    id: str
    phrase: str


@dataclass(frozen=True)
class Region(Place):
    """A named set of cells: its ``kind`` (``"room"``, ``"hallway"`` or ``"area"``) and its passable
    ``cells`` in row-major order."""

    kind: str
    cells: tuple[Cell, ...]


@dataclass(frozen=True)
class Exit(Place):
    """An exit: the ``cell`` of it."""

    cell: Cell


@dataclass(frozen=True)
class Rewards:
    """Reward for entering an exit, entering a fire, and for every step (thesis: +100, -100, -1)."""

    exit: float
    fire: float
    step: float


@dataclass(frozen=True)
class EvacuationCoach:
    """``[coach]``: SPEAR's threshold R_L, the cumulative reward below which the coach steps in, and the
    evacuee's hazard-free exploration before the evacuation: its episodes, and the steps of each."""

    threshold: float
    exploration_episodes: int
    exploration_steps: int


@dataclass(frozen=True)
class Building(DomainText):
    """A validated evacuation building. Build one with :func:`parse_building` or :func:`load_building`.

    Attributes (beyond the file's, :class:`~coachbot.sim.domain_text.DomainText`):
        terrain: The map rows exactly as in the file.
        height: Number of rows.
        width: Number of columns.
        start: The evacuee's start cell (the ``S``).
        exits: All exits, in row-major order of their cells.
        fires: Fire cells (``F``), row-major.
        regions: Named regions, in file order.
        rewards: Exit, fire and step rewards.
        dynamics: Slip (the probability that a move goes another way), discount and episode cap.
        coach: The coach's threshold and the evacuee's exploration.
    """

    terrain: tuple[str, ...]
    height: int
    width: int
    start: Cell
    exits: tuple[Exit, ...]
    fires: tuple[Cell, ...]
    regions: tuple[Region, ...]
    rewards: Rewards
    dynamics: Dynamics
    coach: EvacuationCoach

    def __post_init__(self) -> None:
        region_of: dict[Cell, Region] = {}
        for region in self.regions:
            for cell in region.cells:
                region_of.setdefault(cell, region)
        object.__setattr__(self, "_region_of", region_of)
        object.__setattr__(self, "_exit_at", {e.cell: e for e in self.exits})

    def in_bounds(self, cell: Cell) -> bool:
        """True if ``cell`` is on the map."""
        r, c = cell
        return 0 <= r < self.height and 0 <= c < self.width

    def char_at(self, cell: Cell) -> str:
        """The terrain character at ``cell`` (``'#'`` off the map)."""
        return self.terrain[cell[0]][cell[1]] if self.in_bounds(cell) else WALL

    def is_wall(self, cell: Cell) -> bool:
        """True for walls and for cells off the map."""
        return self.char_at(cell) == WALL

    def is_fire(self, cell: Cell) -> bool:
        """True if ``cell`` is on fire (an ``F``)."""
        return self.char_at(cell) == FIRE

    def passable_cells(self) -> list[Cell]:
        """All non-wall cells in row-major order."""
        return [(r, c) for r, row in enumerate(self.terrain) for c, ch in enumerate(row) if ch != WALL]

    def region_of(self, cell: Cell) -> Region | None:
        """The first region (in file order) containing ``cell``, or None."""
        return self._region_of.get(tuple(cell))  # type: ignore[attr-defined]

    def regions_of(self, cell: Cell) -> list[Region]:
        """Every region containing ``cell``, in file order (regions with ``rects`` may overlap)."""
        cell = tuple(cell)
        return [r for r in self.regions if cell in r.cells]

    def exit_at(self, cell: Cell) -> Exit | None:
        """The exit at ``cell``, or None."""
        return self._exit_at.get(tuple(cell))  # type: ignore[attr-defined]

    def region_by_id(self, region_id: str) -> Region | None:
        """The region with id ``region_id``, or None."""
        return next((r for r in self.regions if r.id == region_id), None)

    def exit_by_id(self, exit_id: str) -> Exit | None:
        """The exit with id ``exit_id``, or None."""
        return next((e for e in self.exits if e.id == exit_id), None)


# ---------------------------------------------------------------------------------------------
# Validation helpers


#: TOML's names for the Python types of its values; bool before int (a bool is an int).
_TYPE_NAMES = ((bool, "a boolean"), (int, "an integer"), (float, "a float"), (str, "a string"), (list, "an array"),
               (dict, "a table"))


def _type_name(value: Any) -> str:
    return next((name for kind, name in _TYPE_NAMES if isinstance(value, kind)), f"a {type(value).__name__}")


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


class _Checker:
    """Raises DomainErrors that point into one file."""

    def __init__(self, text: str, path: str):
        self.text = text
        self.path = path
        self.lines = text.splitlines()
        self.keys = key_lines(text)

    def line(self, key: str | None) -> int | None:
        return key_line(self.keys, key) if key else None

    def fail(self, key: str | None, message: str, line: int | None = None) -> None:
        raise DomainError(self.path, message, line=line if line is not None else self.line(key), key=key)

    def table(self, parent: dict, name: str, key: str, required: bool = True) -> dict | None:
        if name not in parent:
            if required:
                where = f"[{key.rsplit('.', 1)[0]}]" if "." in key else "the file"
                self.fail(key, f"missing section [{key}] in {where}")
            return None
        value = parent[name]
        if not isinstance(value, dict):
            self.fail(key, f"{key} must be a table ([{key}]), got {_type_name(value)} {_short(value)}")
        return value

    def known(self, table: dict, key: str, allowed: tuple[str, ...]) -> None:
        for name in table:
            if name not in allowed:
                hint = difflib.get_close_matches(name, allowed, n=1)
                also = f" (did you mean {hint[0]!r}?)" if hint else ""
                if not key:
                    self.fail(name, f"unknown section {name!r}{also}; expected sections: {', '.join(allowed)}")
                self.fail(f"{key}.{name}", f"unknown key {name!r} in [{key}]{also}; expected one of: "
                          f"{', '.join(allowed)}")

    def value(self, table: dict, name: str, key: str, required: bool = True) -> Any:
        if name not in table:
            if required:
                self.fail(key, f"missing key {name!r} in [{key.rsplit('.', 1)[0]}]")
            return None
        return table[name]

    def string(self, table: dict, name: str, key: str, required: bool = True, default: str = "",
               nonempty: bool = True) -> str:
        value = self.value(table, name, key, required)
        if value is None:
            return default
        if not isinstance(value, str):
            self.fail(key, f"{key} must be a string, got {_type_name(value)} {_short(value)}")
        if nonempty and not value.strip():
            self.fail(key, f"{key} must not be empty, got {value!r}")
        return value

    def number(self, table: dict, name: str, key: str) -> float:
        value = self.value(table, name, key)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            self.fail(key, f"{key} must be a number, got {_type_name(value)} {_short(value)}")
        try:
            number = float(value)
        except OverflowError:
            self.fail(key, f"{key} is too large: {_short(value)}")
        if not math.isfinite(number):
            self.fail(key, f"{key} must be a finite number, got {value!r}")
        return number

    def integer(self, table: dict, name: str, key: str, minimum: int, maximum: int | None = None) -> int:
        value = self.value(table, name, key)
        if isinstance(value, bool) or not isinstance(value, int):
            self.fail(key, f"{key} must be an integer, got {_type_name(value)} {_short(value)}")
        if value < minimum:
            self.fail(key, f"{key} must be at least {minimum}, got {value!r}")
        if maximum is not None and value > maximum:  # coachbot.limits: nothing accepted runs for ever
            self.fail(key, f"{key} must be at most {maximum}, got {value!r}")
        return value

    def grid_rows(self, value: str, key: str) -> list[tuple[str, int | None, int]]:
        """Split a map string into rows, each with its file line (if known) and column offset.

        Leading and trailing blank lines (e.g. the one before the closing ``\"\"\"``) are dropped.
        """
        raw_rows = value.replace("\r\n", "\n").split("\n")
        key_line = self.line(key) if key in self.keys else None
        first_line, first_col = None, 0
        if key_line is not None and key_line <= len(self.lines):
            raw = self.lines[key_line - 1]
            m = re.search(r"=\s*(\"\"\"|''')", raw)
            if m:
                rest = raw[m.end():]
                if rest.strip() == "":
                    first_line = key_line + 1
                else:
                    first_line, first_col = key_line, m.end()
        begin, end = 0, len(raw_rows)
        while begin < end and raw_rows[begin].strip() == "":
            begin += 1
        while end > begin and raw_rows[end - 1].strip() == "":
            end -= 1
        rows: list[tuple[str, int | None, int]] = []
        for i in range(begin, end):
            row = raw_rows[i]
            line, col = None, 0
            if first_line is not None:
                line, col = first_line + i, (first_col if i == 0 else 0)
                if line > len(self.lines) or self.lines[line - 1][col:col + len(row)] != row:
                    line, col = key_line, 0  # escapes or line continuations: fall back to the key
            else:
                line = key_line
            rows.append((row, line, col))
        return rows


def _sector(cell: Cell, height: int, width: int) -> tuple[str, str]:
    """The (vertical, horizontal) compass third of ``cell``: ('north'|''|'south', 'west'|''|'east')."""
    r, c = cell
    vertical = ("north", "", "south")[min(2, r * 3 // max(1, height))]
    horizontal = ("west", "", "east")[min(2, c * 3 // max(1, width))]
    return vertical, horizontal


def exit_side(cell: Cell, height: int, width: int) -> str:
    """The side of the building an exit is on: ``"north"``, ``"south-east"``, ... or ``"central"``.

    An exit on the outer wall takes that wall's side, combined with the third of the wall it is in
    (an exit on the north wall near its east end is ``"north-east"``). An inside exit takes the
    compass third of the building it is in.
    """
    r, c = cell
    vertical, horizontal = _sector(cell, height, width)
    if r == 0:
        vertical = "north"
    elif r == height - 1:
        vertical = "south"
    if c == 0:
        horizontal = "west"
    elif c == width - 1:
        horizontal = "east"
    return "-".join(p for p in (vertical, horizontal) if p) or "central"


_ORDINALS = ("first", "second", "third", "fourth", "fifth", "sixth", "seventh", "eighth", "ninth", "tenth")


def ordinal(n: int) -> str:
    """``1 -> "first"`` ... ``10 -> "tenth"``, then ``"11th"``."""
    if 1 <= n <= len(_ORDINALS):
        return _ORDINALS[n - 1]
    suffix = "th" if 10 <= n % 100 <= 20 else {1: "st", 2: "nd", 3: "rd"}.get(n % 10, "th")
    return f"{n}{suffix}"


def _neighbours(cell: Cell) -> list[Cell]:
    r, c = cell
    return [(r - 1, c), (r + 1, c), (r, c - 1), (r, c + 1)]


# ---------------------------------------------------------------------------------------------
# Parsing

_TOP = ("scenario", "rewards", "dynamics", "coach", "map", "regions", "exits")
_REQUIRED_TOP = ("scenario", "rewards", "dynamics", "coach", "map")


def parse_building(text: str, path: str = "<string>") -> Building:
    """Parse and validate the TOML text of a building.

    Raises:
        DomainError: On any problem, naming ``path``, the line, the dotted key and what was expected.
    """
    path = str(path)
    if not isinstance(text, str):
        raise DomainError(path, f"building text must be a string, got {_type_name(text)}")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        message = str(exc)
        m = re.search(r"at line (\d+), column (\d+)", message)
        if m:
            line = int(m.group(1))
        else:
            line = max(1, len(text.splitlines())) if "end of document" in message else None
        raise DomainError(path, f"invalid TOML: {message}", line=line) from None
    except (ValueError, RecursionError, MemoryError) as exc:  # e.g. an integer too long to convert
        raise DomainError(path, f"invalid TOML: {exc}") from None
    return _build(_Checker(text, path), data)


def _build(ck: _Checker, data: dict) -> Building:
    ck.known(data, "", _TOP)
    for name in _REQUIRED_TOP:
        if name not in data:
            ck.fail(name, f"missing section [{name}]; a building needs [{'], ['.join(_REQUIRED_TOP)}]")

    scenario = ck.table(data, "scenario", "scenario")
    ck.known(scenario, "scenario", ("id", "name", "description"))
    sid = ck.string(scenario, "id", "scenario.id")
    if sid != SCENARIO_ID:
        ck.fail("scenario.id", f"scenario.id must be {SCENARIO_ID!r} for a building, got {sid!r}")
    name = ck.string(scenario, "name", "scenario.name")
    description = ck.string(scenario, "description", "scenario.description", required=False, nonempty=False)

    rw = ck.table(data, "rewards", "rewards")
    ck.known(rw, "rewards", ("exit", "fire", "step"))
    rewards = Rewards(ck.number(rw, "exit", "rewards.exit"), ck.number(rw, "fire", "rewards.fire"),
                      ck.number(rw, "step", "rewards.step"))

    dyn = ck.table(data, "dynamics", "dynamics")
    ck.known(dyn, "dynamics", ("slip", "gamma", "max_steps"))
    slip = ck.number(dyn, "slip", "dynamics.slip")
    if not 0.0 <= slip < 1.0:
        ck.fail("dynamics.slip", f"dynamics.slip must be in [0, 1) (e.g. 0 or 0.15), got {dyn['slip']!r}")
    gamma = ck.number(dyn, "gamma", "dynamics.gamma")
    if not 0.0 < gamma <= 1.0:
        ck.fail("dynamics.gamma", f"dynamics.gamma must be in (0, 1], got {dyn['gamma']!r}")
    max_steps = ck.integer(dyn, "max_steps", "dynamics.max_steps", 1, MAX_STEPS)

    coach = ck.table(data, "coach", "coach")
    ck.known(coach, "coach", ("threshold", "exploration_episodes", "exploration_steps"))
    threshold = ck.number(coach, "threshold", "coach.threshold")
    episodes = ck.integer(coach, "exploration_episodes", "coach.exploration_episodes", 0, MAX_EPISODES)
    steps = ck.integer(coach, "exploration_steps", "coach.exploration_steps", 1, MAX_EXPLORATION_STEPS)

    mp = ck.table(data, "map", "map")
    ck.known(mp, "map", ("terrain", "regions"))
    terrain, cells_by_char, row_line = _terrain(ck, mp)
    height, width = len(terrain), len(terrain[0])

    starts = cells_by_char[START]
    if len(starts) != 1:
        where = ", ".join(str(list(c)) for c in starts) or "none"
        line = row_line.get(starts[1][0]) if len(starts) > 1 else ck.line("map.terrain")
        ck.fail("map.terrain", f"the map must have exactly one start 'S', found {len(starts)} ({where})", line)
    start = starts[0]
    if not cells_by_char[EXIT]:
        ck.fail("map.terrain", "the map has no exit: mark at least one cell 'E'")

    for r in range(height):
        for c in range(width):
            if (r in (0, height - 1) or c in (0, width - 1)) and terrain[r][c] not in (WALL, EXIT):
                ck.fail("map.terrain", f"the outer border must be walls '#' or exits 'E' so nobody walks off "
                        f"the map, but cell [{r}, {c}] is {terrain[r][c]!r}", row_line.get(r))

    exits = _exits(ck, data, terrain, cells_by_char[EXIT], row_line)
    regions = _regions(ck, data, mp, terrain, exits)

    reached = {start}
    queue = deque([start])
    while queue:
        cell = queue.popleft()
        for nxt in _neighbours(cell):
            r, c = nxt
            if 0 <= r < height and 0 <= c < width and terrain[r][c] != WALL and nxt not in reached:
                reached.add(nxt)
                queue.append(nxt)
    named = set(data.get("exits", {}))
    for e in exits:
        if e.cell not in reached:
            key = f"exits.{e.id}.at" if e.id in named else "map.terrain"
            line = ck.line(key) if e.id in named else row_line.get(e.cell[0])
            ck.fail(key, f"exit {e.id!r} at {list(e.cell)} cannot be reached from the start {list(start)}: "
                    "walls cut it off; open a way through", line)

    return Building(
        path=ck.path, name=name, description=description, terrain=tuple(terrain), height=height, width=width,
        start=start, exits=exits, fires=tuple(cells_by_char[FIRE]), regions=regions, rewards=rewards,
        dynamics=Dynamics(slip, gamma, max_steps), coach=EvacuationCoach(threshold, episodes, steps), source=ck.text,
    )


def _terrain(ck: _Checker, mp: dict) -> tuple[list[str], dict[str, list[Cell]], dict[int, int | None]]:
    value = ck.string(mp, "terrain", "map.terrain")
    rows = ck.grid_rows(value, "map.terrain")
    if len(rows) > MAX_MAP_SIDE or max((len(r[0]) for r in rows), default=0) > MAX_MAP_SIDE:
        ck.fail("map.terrain", f"map.terrain is {len(rows)} rows of up to {max(len(r[0]) for r in rows)} "
                               f"characters; maps are at most {MAX_MAP_SIDE}x{MAX_MAP_SIDE}")
    if len(rows) < 3:
        ck.fail("map.terrain", f"map.terrain must have at least 3 rows, got {len(rows)}")
    width = len(rows[0][0])
    if width < 3:
        ck.fail("map.terrain", f"map.terrain rows must be at least 3 characters wide, got {rows[0][0]!r}",
                rows[0][1])
    cells: dict[str, list[Cell]] = {ch: [] for ch in TERRAIN_CHARS}
    for r, (row, line, col0) in enumerate(rows):
        if len(row) != width:
            ck.fail("map.terrain", f"map.terrain row {r} is {len(row)} characters wide but row 0 is {width}: "
                    f"all rows must be the same length (row {r} is {row!r})", line)
        for c, ch in enumerate(row):
            if ch not in cells:
                ck.fail("map.terrain", f"unknown terrain character {ch!r} at row {r}, column {c} "
                        f"(file column {col0 + c + 1}); expected one of '#' wall, '.' floor, 'E' exit, "
                        "'F' fire, 'S' start", line)
            cells[ch].append((r, c))
    return [row for row, _, _ in rows], cells, {r: line for r, (_, line, _) in enumerate(rows)}


def _exits(ck: _Checker, data: dict, terrain: list[str], exit_cells: list[Cell],
           row_line: dict[int, int | None]) -> tuple[Exit, ...]:
    height, width = len(terrain), len(terrain[0])
    table = ck.table(data, "exits", "exits", required=False) or {}
    named: dict[Cell, Exit] = {}
    for eid, spec in table.items():
        key = f"exits.{eid}"
        if not _ID_RE.match(eid):
            ck.fail(key, f"exit id {eid!r} must be letters, digits, '_' or '-' (starting with a letter or digit)")
        if not isinstance(spec, dict):
            ck.fail(key, f"{key} must be a table ([{key}] with 'at' and 'phrase'), got "
                    f"{_type_name(spec)} {_short(spec)}")
        ck.known(spec, key, ("at", "phrase"))
        at = ck.value(spec, "at", f"{key}.at")
        if (not isinstance(at, list) or len(at) != 2
                or any(isinstance(v, bool) or not isinstance(v, int) for v in at)):
            ck.fail(f"{key}.at", f"{key}.at must be [row, col], two integers, got {_short(at)}")
        cell = (at[0], at[1])
        if not (0 <= cell[0] < height and 0 <= cell[1] < width):
            ck.fail(f"{key}.at", f"{key}.at {at!r} is off the map (rows 0-{height - 1}, columns 0-{width - 1})")
        if terrain[cell[0]][cell[1]] != EXIT:
            ck.fail(f"{key}.at", f"{key}.at {at!r} must be on an exit 'E', but that cell is "
                    f"{terrain[cell[0]][cell[1]]!r}")
        phrase = ck.string(spec, "phrase", f"{key}.phrase")
        if cell in named:
            ck.fail(f"{key}.at", f"{key}.at {at!r} is already exit {named[cell].id!r}; one name per exit cell")
        named[cell] = Exit(eid, phrase, cell)

    taken = {e.id for e in named.values()}
    regions = data.get("regions")
    if isinstance(regions, dict):
        taken |= {spec["id"] for spec in regions.values() if isinstance(spec, dict) and isinstance(spec.get("id"), str)}
    unnamed = [c for c in exit_cells if c not in named]
    by_side: dict[str, list[Cell]] = {}
    for cell in unnamed:
        by_side.setdefault(exit_side(cell, height, width), []).append(cell)
    auto: dict[Cell, Exit] = {}
    for side, cells in by_side.items():
        if len(cells) == 1 and side not in taken:
            auto[cells[0]] = Exit(side, f"the {side} exit", cells[0])
            continue
        n = 0
        for cell in cells:
            n += 1
            while f"{side}-{n}" in taken:
                n += 1
            auto[cell] = Exit(f"{side}-{n}", f"the {ordinal(n)} {side} exit", cell)
    return tuple(named.get(c) or auto[c] for c in exit_cells)


def _regions(ck: _Checker, data: dict, mp: dict, terrain: list[str], exits: tuple[Exit, ...]) -> tuple[Region, ...]:
    height, width = len(terrain), len(terrain[0])
    table = ck.table(data, "regions", "regions", required=False) or {}
    overlay_cells: dict[str, list[Cell]] = {}
    if "regions" in mp:
        value = ck.string(mp, "regions", "map.regions")
        rows = ck.grid_rows(value, "map.regions")
        if len(rows) != height:
            ck.fail("map.regions", f"map.regions has {len(rows)} rows but map.terrain has {height}: the overlay "
                    "must have the same shape as the terrain", rows[-1][1] if rows else None)
        for r, (row, line, col0) in enumerate(rows):
            if len(row) != width:
                ck.fail("map.regions", f"map.regions row {r} is {len(row)} characters wide but the terrain is "
                        f"{width}: the overlay must have the same shape (row {r} is {row!r})", line)
            for c, ch in enumerate(row):
                if ch in OVERLAY_NONE:
                    continue
                if ch not in REGION_KEY_CHARS:
                    ck.fail("map.regions", f"unknown overlay character {ch!r} at row {r}, column {c} (file column "
                            f"{col0 + c + 1}); use a region letter or digit, or '.' for none", line)
                if ch not in table:
                    ck.fail("map.regions", f"overlay letter {ch!r} at row {r}, column {c} has no [regions.{ch}] "
                            "section", line)
                if terrain[r][c] == WALL:
                    ck.fail("map.regions", f"overlay letter {ch!r} at row {r}, column {c} marks a wall; regions "
                            "hold only passable cells (check the overlay lines up with the terrain)", line)
                overlay_cells.setdefault(ch, []).append((r, c))

    exit_ids = {e.id for e in exits}
    seen: dict[str, str] = {}
    regions: list[Region] = []
    for letter, spec in table.items():
        key = f"regions.{letter}"
        if len(letter) != 1 or letter not in REGION_KEY_CHARS:
            ck.fail(key, f"region key {letter!r} must be a single letter or digit: the character that marks "
                    "its cells in map.regions")
        if not isinstance(spec, dict):
            ck.fail(key, f"{key} must be a table ([{key}] with id, phrase, kind), got "
                    f"{_type_name(spec)} {_short(spec)}")
        ck.known(spec, key, ("id", "phrase", "kind", "rects"))
        rid = ck.string(spec, "id", f"{key}.id")
        if not _ID_RE.match(rid):
            ck.fail(f"{key}.id", f"{key}.id {rid!r} must be letters, digits, '_' or '-' (starting with a "
                    "letter or digit)")
        if rid in seen:
            ck.fail(f"{key}.id", f"{key}.id {rid!r} is already the id of [regions.{seen[rid]}]; region ids "
                    "must be unique")
        if rid in exit_ids:
            ck.fail(f"{key}.id", f"{key}.id {rid!r} is also an exit id; region and exit ids must differ")
        seen[rid] = letter
        phrase = ck.string(spec, "phrase", f"{key}.phrase")
        kind = ck.string(spec, "kind", f"{key}.kind")
        if kind not in REGION_KINDS:
            ck.fail(f"{key}.kind", f"{key}.kind must be one of {', '.join(REGION_KINDS)}, got {kind!r}")
        cells = set(overlay_cells.get(letter, []))
        rects = spec.get("rects", [])
        if not isinstance(rects, list):
            ck.fail(f"{key}.rects", f"{key}.rects must be an array of [row0, col0, row1, col1], got "
                    f"{_type_name(rects)} {_short(rects)}")
        for rect in rects:
            if (not isinstance(rect, list) or len(rect) != 4
                    or any(isinstance(v, bool) or not isinstance(v, int) for v in rect)):
                ck.fail(f"{key}.rects", f"each of {key}.rects must be [row0, col0, row1, col1] (four integers, "
                        f"inclusive corners), got {_short(rect)}")
            r0, c0, r1, c1 = rect
            if not (0 <= r0 <= r1 < height and 0 <= c0 <= c1 < width):
                ck.fail(f"{key}.rects", f"{key}.rects entry {rect!r} must have 0 <= row0 <= row1 < {height} and "
                        f"0 <= col0 <= col1 < {width}")
            cells |= {(r, c) for r in range(r0, r1 + 1) for c in range(c0, c1 + 1) if terrain[r][c] != WALL}
        if not cells:
            ck.fail(key, f"region {rid!r} ([{key}]) has no cells: mark some passable cells {letter!r} in "
                    "map.regions" + (" or give rects that cover floor" if rects else ""))
        regions.append(Region(rid, phrase, kind, tuple(sorted(cells))))
    return tuple(regions)


# ---------------------------------------------------------------------------------------------
# Files


def load_building(path: str | Path) -> Building:
    """Read and validate the building file at ``path``."""
    path = Path(path)
    try:
        text = read_text(path)
    except FileNotFoundError:
        raise DomainError(path, "no such building file") from None
    except IsADirectoryError:
        raise DomainError(path, "is a directory, expected a building .toml file") from None
    except UnicodeDecodeError as exc:
        raise DomainError(path, f"not UTF-8 text: {exc}") from None
    except OSError as exc:
        raise DomainError(path, f"cannot read the file: {exc.strerror or exc}") from None
    return parse_building(text, str(path))


def domains_root() -> Path:
    """The ``domains`` directory: ``$COACHBOT_DOMAINS`` if set, else coachbot's data (:mod:`coachbot.paths`)."""
    from coachbot.paths import domains_dir

    return domains_dir()


def default_building_path() -> Path:
    """The default building: ``domains/evacuation/tutorial.toml``."""
    return domains_root() / "evacuation" / "tutorial.toml"


def list_buildings() -> dict[str, Path]:
    """Every building file in ``domains/evacuation``, by name (the file stem), sorted by name."""
    folder = domains_root() / "evacuation"
    if not folder.is_dir():
        return {}
    return {p.stem: p for p in sorted(folder.glob("*.toml"))}
