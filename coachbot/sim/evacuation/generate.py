"""Random evacuation buildings, after thesis section 3.2.5.1.

"The building layout for each trial is generated with a stochastic placement of rooms, hallways,
and exits over a gridworld of fixed size", e.g. 40x40 with 10 rooms, 40 hallways and 5 exits.
:func:`generate_building` does that and returns the building as TOML text in the domain format
(see ``domains/evacuation/tutorial.toml``), so a generated building can be saved, edited and
loaded like a hand-made one.

The layout, step by step, all randomness from the ``rng`` argument:

1. Rooms: non-overlapping rectangles of floor with walls around them.
2. Hallways: ``hallways`` straight one-cell-wide corridor segments, each starting from the network
   carved so far, so the segments form one connected network outside the rooms.
3. Doors: each room gets one or two doors onto an adjacent hallway.
4. Exits: ``exits`` cells on the outer wall, spread apart.
5. Anything still cut off (a room with no hallway beside it, an exit) is joined to the rest by
   carving the cheapest path, so every exit is reachable from anywhere.
6. Start: a random room (or hallway) cell at least three steps from every exit.
7. Fires: the first on a cell every shortest path to the nearest exit goes through (so the
   obvious way out is blocked), the rest at random; never next to the start, and always leaving
   at least one exit reachable without crossing fire.

Regions: every room is a region ("room 3", numbered row-major), and every long straight run of
hallway is one too, named by the compass third of the building it lies in ("the north-west
hallway"); when several share a third they are told apart by direction ("the east-west hallway in
the north-west") and then by order ("the second east-west hallway in the north-west"). At most 62
regions (the overlay letters a-z, A-Z, 0-9): rooms first, then the longest hallways.
"""

from __future__ import annotations

import argparse
import heapq
import json
import sys
from collections import deque
from pathlib import Path

import numpy as np

from coachbot.errors import GenerationError
from coachbot.sim.evacuation.building import REGION_KEY_CHARS, _sector, ordinal, parse_building

Cell = tuple[int, int]
_DIRS = ((-1, 0), (1, 0), (0, -1), (0, 1))


def _q(text: str) -> str:
    """A TOML basic string (JSON string syntax is a subset of it for these characters)."""
    return json.dumps(text, ensure_ascii=False)


def _num(x: float) -> str:
    return repr(float(x))


class _Layout:
    """The map being carved, steps 1 to 5 of the module docstring: rooms, hallways, doors, exits and
    whatever joins them; the start, the fires and the regions are then read off the finished map."""

    def __init__(self, rng: np.random.Generator, height: int, width: int):
        self.rng = rng
        self.h, self.w = height, width
        self.open = [[False] * width for _ in range(height)]
        self.room_of = [[-1] * width for _ in range(height)]  # room index of floor cells
        self.reserved = [[False] * width for _ in range(height)]  # room walls
        self.hall: set[Cell] = set()
        self.hall_list: list[Cell] = []
        self.rooms: list[tuple[int, int, int, int]] = []  # floor r0, c0, r1, c1 (inclusive)
        self.doors: set[Cell] = set()
        self.exits: list[Cell] = []

    def rand(self, lo: int, hi: int) -> int:
        """Uniform integer in [lo, hi]."""
        return int(self.rng.integers(lo, hi + 1))

    def interior(self, r: int, c: int) -> bool:
        return 1 <= r <= self.h - 2 and 1 <= c <= self.w - 2

    # -- rooms ------------------------------------------------------------------------------
    def place_rooms(self, n: int) -> None:
        max_side = max(3, min(self.h, self.w) // 6)
        for _ in range(n):
            for attempt in range(400):
                side = max_side if attempt < 200 else 3
                rh, rw = self.rand(3, side), self.rand(3, side)
                if rh > self.h - 2 or rw > self.w - 2:
                    continue
                r0, c0 = self.rand(1, self.h - 1 - rh), self.rand(1, self.w - 1 - rw)
                r1, c1 = r0 + rh - 1, c0 + rw - 1
                gap = 3 if attempt < 300 else 1  # prefer room for a hallway between rooms
                if any(r0 - gap <= b1 and b0 <= r1 + gap and c0 - gap <= d1 and d0 <= c1 + gap
                       for b0, d0, b1, d1 in self.rooms):
                    continue
                index = len(self.rooms)
                self.rooms.append((r0, c0, r1, c1))
                for r in range(r0 - 1, r1 + 2):
                    for c in range(c0 - 1, c1 + 2):
                        if r0 <= r <= r1 and c0 <= c <= c1:
                            self.open[r][c] = True
                            self.room_of[r][c] = index
                        else:
                            self.reserved[r][c] = True
                break
            else:
                raise GenerationError(f"cannot fit {n} rooms in a {self.h}x{self.w} building; ask for fewer rooms")
        for r in range(self.h):  # a cell can be one room's wall and another's floor only with gap 0
            for c in range(self.w):
                if self.room_of[r][c] >= 0:
                    self.reserved[r][c] = False

    # -- hallways ---------------------------------------------------------------------------
    def _makes_block(self, r: int, c: int) -> bool:
        """True if opening (r, c) would make a 2x2 block of open cells (keeps corridors 1 wide)."""
        o = self.open
        for dr in (-1, 0):
            for dc in (-1, 0):
                cells = [(r + dr + i, c + dc + j) for i in (0, 1) for j in (0, 1)]
                if all((a, b) == (r, c) or o[a][b] for a, b in cells):
                    return True
        return False

    def _can_carve(self, r: int, c: int) -> bool:
        return (self.interior(r, c) and not self.reserved[r][c] and self.room_of[r][c] < 0
                and not self._makes_block(r, c))

    def _carve_hall(self, cell: Cell) -> None:
        r, c = cell
        if not self.open[r][c]:
            self.open[r][c] = True
        if cell not in self.hall:
            self.hall.add(cell)
            self.hall_list.append(cell)

    def carve_hallways(self, n: int) -> None:
        if n <= 0:
            return
        free = [(r, c) for r in range(1, self.h - 1) for c in range(1, self.w - 1)
                if not self.reserved[r][c] and self.room_of[r][c] < 0]
        if not free:
            return
        self._carve_hall(free[self.rand(0, len(free) - 1)])
        max_len = max(4, min(self.h, self.w) // 3)
        for _ in range(n):
            for _attempt in range(40):
                r, c = self.hall_list[self.rand(0, len(self.hall_list) - 1)]
                dr, dc = _DIRS[self.rand(0, 3)]
                length = self.rand(3, max_len)
                new: list[Cell] = []
                for _step in range(length):
                    r, c = r + dr, c + dc
                    if (r, c) in self.hall:
                        continue
                    if not self._can_carve(r, c):
                        break
                    self._carve_hall((r, c))
                    new.append((r, c))
                if len(new) >= 2:
                    break
                for cell in new:  # too short to count as a segment: undo
                    self.hall.discard(cell)
                    self.hall_list.remove(cell)
                    self.open[cell[0]][cell[1]] = False

    # -- doors ------------------------------------------------------------------------------
    def place_doors(self) -> None:
        for _index, (r0, c0, r1, c1) in enumerate(self.rooms):
            options: list[Cell] = []
            walls = ([(r0 - 1, c, -1, 0) for c in range(c0, c1 + 1)] + [(r1 + 1, c, 1, 0) for c in range(c0, c1 + 1)]
                     + [(r, c0 - 1, 0, -1) for r in range(r0, r1 + 1)] + [(r, c1 + 1, 0, 1) for r in range(r0, r1 + 1)])
            for r, c, dr, dc in walls:
                if self.interior(r, c) and (r + dr, c + dc) in self.hall:
                    options.append((r, c))
            if not options:
                continue
            count = 2 if len(options) > 3 and self.rng.random() < 0.4 else 1
            for _ in range(count):
                r, c = options.pop(self.rand(0, len(options) - 1))
                self.open[r][c] = True
                self.reserved[r][c] = False
                self.doors.add((r, c))
                options = [o for o in options if abs(o[0] - r) + abs(o[1] - c) > 2]
                if not options:
                    break

    # -- exits ------------------------------------------------------------------------------
    def place_exits(self, n: int) -> None:
        h, w = self.h, self.w
        border = ([(0, c) for c in range(1, w - 1)] + [(h - 1, c) for c in range(1, w - 1)]
                  + [(r, 0) for r in range(1, h - 1)] + [(r, w - 1) for r in range(1, h - 1)])
        if n > len(border) // 2:
            raise GenerationError(f"cannot place {n} exits on the outer wall of a {h}x{w} building")

        def inward(cell: Cell) -> Cell:
            r, c = cell
            return (1 if r == 0 else h - 2 if r == h - 1 else r, 1 if c == 0 else w - 2 if c == w - 1 else c)

        for _ in range(n):
            best, best_score = None, -1.0
            for _sample in range(12):
                cell = border[self.rand(0, len(border) - 1)]
                near = min((abs(cell[0] - e[0]) + abs(cell[1] - e[1]) for e in self.exits), default=h + w)
                if near < 2:
                    continue
                ir, ic = inward(cell)
                score = near + (4 if self.open[ir][ic] else 0) + float(self.rng.random())
                if score > best_score:
                    best, best_score = cell, score
            if best is None:
                best = next(c for c in border if all(abs(c[0] - e[0]) + abs(c[1] - e[1]) >= 2 for e in self.exits))
            self.exits.append(best)
            self.open[best[0]][best[1]] = True

    # -- connectivity -----------------------------------------------------------------------
    def components(self) -> list[list[Cell]]:
        seen = [[False] * self.w for _ in range(self.h)]
        comps: list[list[Cell]] = []
        for r in range(self.h):
            for c in range(self.w):
                if self.open[r][c] and not seen[r][c]:
                    comp, queue = [], deque([(r, c)])
                    seen[r][c] = True
                    while queue:
                        a, b = queue.popleft()
                        comp.append((a, b))
                        for da, db in _DIRS:
                            x, y = a + da, b + db
                            if 0 <= x < self.h and 0 <= y < self.w and self.open[x][y] and not seen[x][y]:
                                seen[x][y] = True
                                queue.append((x, y))
                    comps.append(comp)
        return comps

    def connect(self) -> None:
        """Join every open component to the largest by carving the cheapest path between them."""
        while True:
            comps = self.components()
            if len(comps) <= 1:
                return
            comps.sort(key=lambda cs: (-len(cs), cs[0]))
            main = set(comps[0])
            self._join(comps[1], main)

    def _join(self, comp: list[Cell], main: set[Cell]) -> None:
        # Dijkstra from comp through the interior: open cells are free, plain walls cost 1,
        # room walls 4 (doors are better than holes along a room's side).
        dist = {cell: 0 for cell in comp}
        prev: dict[Cell, Cell] = {}
        heap = [(0, cell) for cell in comp]
        heapq.heapify(heap)
        while heap:
            d, cell = heapq.heappop(heap)
            if d > dist.get(cell, 1 << 30):
                continue
            if cell in main:
                while cell in prev:
                    r, c = cell
                    if not self.open[r][c]:
                        self.open[r][c] = True
                        if self.reserved[r][c]:
                            self.reserved[r][c] = False
                            self.doors.add(cell)
                        else:
                            self._carve_hall(cell)
                    cell = prev[cell]
                return
            r, c = cell
            for dr, dc in _DIRS:
                x, y = r + dr, c + dc
                if not (0 <= x < self.h and 0 <= y < self.w):
                    continue
                if not self.open[x][y] and not self.interior(x, y):
                    continue
                step = 0 if self.open[x][y] else (4 if self.reserved[x][y] else 1)
                if d + step < dist.get((x, y), 1 << 30):
                    dist[(x, y)] = d + step
                    prev[(x, y)] = cell
                    heapq.heappush(heap, (d + step, (x, y)))
        raise AssertionError("interior is always connected")  # pragma: no cover

    # -- the finished map -------------------------------------------------------------------
    def bfs(self, source: Cell, blocked: set[Cell] = frozenset()) -> dict[Cell, int]:
        dist = {source: 0}
        queue = deque([source])
        while queue:
            r, c = queue.popleft()
            for dr, dc in _DIRS:
                x, y = r + dr, c + dc
                if (0 <= x < self.h and 0 <= y < self.w and self.open[x][y] and (x, y) not in dist
                        and (x, y) not in blocked):
                    dist[(x, y)] = dist[(r, c)] + 1
                    queue.append((x, y))
        return dist


# -- start and fires (steps 6 and 7: on the finished map) ------------------------------------
def _choose_start(lay: _Layout) -> Cell:
    """A random room cell (else hallway cell) at least three steps from every exit."""
    exits = set(lay.exits)
    room_cells = [(r, c) for r in range(lay.h) for c in range(lay.w) if lay.room_of[r][c] >= 0]
    other = [(r, c) for r in range(lay.h) for c in range(lay.w)
             if lay.open[r][c] and (r, c) not in exits and lay.room_of[r][c] < 0]
    for pool in (room_cells, other):
        ok = [cell for cell in pool if all(abs(cell[0] - e[0]) + abs(cell[1] - e[1]) >= 3 for e in exits)]
        if ok:
            return ok[lay.rand(0, len(ok) - 1)]
    pool = room_cells + other
    return pool[lay.rand(0, len(pool) - 1)]


def _place_fires(lay: _Layout, start: Cell, n: int, placement: str = "route") -> list[Cell]:
    """Up to ``n`` fires, each leaving an exit reachable from ``start`` (see ``fire_placement``)."""
    exits = set(lay.exits)
    fires: list[Cell] = []

    def allowed(cell: Cell) -> bool:
        return (cell not in exits and cell != start and cell not in fires
                and max(abs(cell[0] - start[0]), abs(cell[1] - start[1])) > 1)

    def safe_with(cell: Cell) -> bool:
        reach = lay.bfs(start, set(fires) | {cell})
        return any(e in reach for e in exits)

    if n <= 0:
        return fires
    dist = lay.bfs(start)
    if placement == "uniform":
        cuts: list[Cell] = []
    else:
        cuts = _route_cuts(lay, start, dist, allowed)
    while cuts:
        cell = cuts.pop(lay.rand(0, len(cuts) - 1))
        if safe_with(cell):
            fires.append(cell)
            break
    candidates = [(r, c) for r in range(lay.h) for c in range(lay.w) if lay.open[r][c]]
    tries = 0
    while len(fires) < n and tries < 60 * n:
        tries += 1
        cell = candidates[lay.rand(0, len(candidates) - 1)]
        if allowed(cell) and safe_with(cell):
            fires.append(cell)
    return fires


def _route_cuts(lay: _Layout, start: Cell, dist: dict[Cell, int], allowed) -> list[Cell]:
    """The cells every shortest route from the start to its nearest exit passes through."""
    nearest = min(lay.exits, key=lambda e: (dist[e], e))
    to_exit = lay.bfs(nearest)
    total = dist[nearest]
    levels: dict[int, list[Cell]] = {}
    for cell, d in dist.items():
        if d + to_exit.get(cell, 1 << 30) == total:
            levels.setdefault(d, []).append(cell)
    return [cells[0] for d, cells in sorted(levels.items()) if len(cells) == 1 and allowed(cells[0])]


# -- regions ---------------------------------------------------------------------------------
def _hallway_runs(lay: _Layout, min_len: int) -> list[tuple[str, list[Cell]]]:
    """Maximal straight runs of hallway cells, longest first, each cell in at most one run."""
    hall = lay.hall - lay.doors
    lines = [("east-west", [(r, c) for c in range(lay.w)]) for r in range(lay.h)]
    lines += [("north-south", [(r, c) for r in range(lay.h)]) for c in range(lay.w)]
    runs: list[tuple[str, list[Cell]]] = []
    for orient, line in lines:
        run: list[Cell] = []
        for cell in [*line, None]:  # None ends the last run
            if cell is not None and cell in hall:
                run.append(cell)
            else:
                if len(run) >= min_len:
                    runs.append((orient, run))
                run = []
    runs.sort(key=lambda item: (-len(item[1]), item[1][0], item[0]))
    taken: set[Cell] = set()
    out: list[tuple[str, list[Cell]]] = []
    for orient, cells in runs:
        mine = [cell for cell in cells if cell not in taken]
        if len(mine) >= min_len:
            taken.update(mine)
            out.append((orient, mine))
    return out


def _place_name(vertical: str, horizontal: str) -> str:
    return "-".join(p for p in (vertical, horizontal) if p) or "central"


def _hallway_phrases(halls: list[tuple[str, list[Cell]]], height: int, width: int) -> list[str]:
    """Readable, unique phrases for hallway runs (see the module docstring)."""
    info = []
    for orient, cells in halls:
        cr = sum(r for r, _ in cells) / len(cells)
        cc = sum(c for _, c in cells) / len(cells)
        sector = _place_name(*_sector((int(cr), int(cc)), height, width))
        info.append((sector, orient, (cr, cc)))
    phrases = [""] * len(halls)
    by_sector: dict[str, list[int]] = {}
    for i, (sector, _, _) in enumerate(info):
        by_sector.setdefault(sector, []).append(i)
    for sector, members in by_sector.items():
        place = "the centre" if sector == "central" else f"the {sector}"
        if len(members) == 1:
            phrases[members[0]] = f"the {sector} hallway"
            continue
        by_orient: dict[str, list[int]] = {}
        for i in members:
            by_orient.setdefault(info[i][1], []).append(i)
        for orient, group in by_orient.items():
            if len(group) == 1:
                phrases[group[0]] = f"the {orient} hallway in {place}"
                continue
            # order north to south for east-west runs, west to east for north-south runs
            group.sort(key=lambda i: info[i][2] if orient == "east-west" else info[i][2][::-1])
            for n, i in enumerate(group, 1):
                phrases[i] = f"the {ordinal(n)} {orient} hallway in {place}"
    return phrases


def generate_building(
    rng: np.random.Generator,
    *,
    height: int = 40,
    width: int = 40,
    rooms: int = 10,
    hallways: int = 40,
    exits: int = 5,
    fires: int = 6,
    name: str | None = None,
    description: str | None = None,
    slip: float = 0.0,
    gamma: float = 0.95,
    max_steps: int | None = None,
    threshold: float = -50.0,
    exploration_episodes: int = 25,
    exploration_steps: int | None = None,
    rewards: tuple[float, float, float] = (100.0, -100.0, -1.0),
    fire_placement: str = "route",
) -> str:
    """Generate a random building and return it as TOML text in the domain format.

    Args:
        rng: The only source of randomness: the same seed gives the same text.
        height, width: Map size including the outer wall (at least 7 each).
        rooms: Number of rooms (raises GenerationError, a ValueError, if they cannot fit).
        hallways: Number of straight corridor segments carved.
        exits: Exact number of exits, all on the outer wall and reachable from the start.
        fires: Number of fire cells (fewer only if no more can be placed safely).
        name, description: For ``[scenario]``; defaults describe the parameters.
        slip, gamma, max_steps, threshold, exploration_episodes, exploration_steps, rewards: The
            other sections; ``max_steps`` defaults to max(100, height*width/4) and
            ``exploration_steps`` to 2*(height+width).
        fire_placement: ``"route"`` (default) puts the first fire on a cell that every shortest route
            from the start to its nearest exit passes through, so the evacuee's first plan meets it;
            ``"uniform"`` places every fire uniformly at random, as the thesis does. Either way
            each fire keeps some exit reachable from the start.

    Returns:
        TOML text that :func:`~coachbot.sim.evacuation.building.parse_building` accepts.
    """
    if height < 7 or width < 7:
        raise GenerationError(f"a generated building must be at least 7x7, got {height}x{width}")
    if rooms < 0 or hallways < 0 or fires < 0:
        raise GenerationError("rooms, hallways and fires must be >= 0")
    if fire_placement not in ("route", "uniform"):
        raise GenerationError(f"fire_placement must be 'route' or 'uniform', got {fire_placement!r}")
    if exits < 1:
        raise GenerationError(f"a building needs at least one exit, got exits={exits}")
    lay = _Layout(rng, height, width)
    lay.place_rooms(rooms)
    lay.carve_hallways(hallways)
    lay.place_doors()
    lay.place_exits(exits)
    lay.connect()
    start = _choose_start(lay)
    fire_cells = set(_place_fires(lay, start, fires, fire_placement))

    exit_cells = set(lay.exits)
    rows = []
    for r in range(height):
        chars = []
        for c in range(width):
            cell = (r, c)
            if cell == start:
                chars.append("S")
            elif cell in exit_cells:
                chars.append("E")
            elif cell in fire_cells:
                chars.append("F")
            else:
                chars.append("." if lay.open[r][c] else "#")
        rows.append("".join(chars))

    # Regions: rooms (numbered row-major), then hallway runs, longest first, up to 62 letters.
    overlay = [["."] * width for _ in range(height)]
    sections: list[str] = []
    letters = iter(REGION_KEY_CHARS)
    order = sorted(range(len(lay.rooms)), key=lambda i: lay.rooms[i][:2])
    budget = len(REGION_KEY_CHARS)
    for n, index in enumerate(order[:budget], 1):
        letter = next(letters)
        r0, c0, r1, c1 = lay.rooms[index]
        for r in range(r0, r1 + 1):
            for c in range(c0, c1 + 1):
                overlay[r][c] = letter
        sections.append(f'[regions.{letter}]\nid = "room_{n}"\nphrase = "room {n}"\nkind = "room"\n')
    halls = _hallway_runs(lay, min_len=max(4, min(height, width) // 8))[: max(0, budget - len(order))]
    halls.sort(key=lambda item: min(item[1]))
    for n, ((_orient, cells), phrase) in enumerate(zip(halls, _hallway_phrases(halls, height, width)), 1):
        letter = next(letters)
        for r, c in cells:
            overlay[r][c] = letter
        sections.append(f'[regions.{letter}]\nid = "hallway_{n}"\nphrase = {_q(phrase)}\nkind = "hallway"\n')

    if name is None:
        name = f"Random {height}x{width} building"
    if description is None:
        description = (f"Generated: {len(lay.rooms)} rooms, {hallways} hallway segments, {exits} exits, "
                       f"{len(fire_cells)} fires.")
    if max_steps is None:
        max_steps = max(100, height * width // 4)
    if exploration_steps is None:
        exploration_steps = 2 * (height + width)
    out = [
        "# Generated by coachbot.sim.evacuation.generate; format: see domains/evacuation/tutorial.toml.",
        "",
        "[scenario]",
        'id = "evacuation"',
        f"name = {_q(name)}",
        f"description = {_q(description)}",
        "",
        "[rewards]",
        f"exit = {_num(rewards[0])}",
        f"fire = {_num(rewards[1])}",
        f"step = {_num(rewards[2])}",
        "",
        "[dynamics]",
        f"slip = {_num(slip)}",
        f"gamma = {_num(gamma)}",
        f"max_steps = {int(max_steps)}",
        "",
        "[coach]",
        f"threshold = {_num(threshold)}",
        f"exploration_episodes = {int(exploration_episodes)}",
        f"exploration_steps = {int(exploration_steps)}",
        "",
        "[map]",
        'terrain = """',
        *rows,
        '"""',
        'regions = """',
        *("".join(row) for row in overlay),
        '"""',
        "",
    ]
    return "\n".join(out) + "\n" + "\n".join(sections)


def write_building(text: str, path: str | Path) -> Path:
    """Validate building ``text`` and write it to ``path`` (creating folders); return the path.

    Raises:
        DomainError: If the text is not a valid building (nothing is written).
    """
    path = Path(path)
    parse_building(text, str(path))
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text, encoding="utf-8")
    return path


def main(argv: list[str] | None = None) -> int:
    """``python -m coachbot.sim.evacuation.generate --seed 3 [-o out.toml]``: print or save a building."""
    ap = argparse.ArgumentParser(description="Generate a random evacuation building (TOML).")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--height", type=int, default=40)
    ap.add_argument("--width", type=int, default=40)
    ap.add_argument("--rooms", type=int, default=10)
    ap.add_argument("--hallways", type=int, default=40)
    ap.add_argument("--exits", type=int, default=5)
    ap.add_argument("--fires", type=int, default=6)
    ap.add_argument("--slip", type=float, default=0.0)
    ap.add_argument("--name", default=None)
    ap.add_argument("-o", "--output", default=None, help="file to write (default: print)")
    args = ap.parse_args(argv)
    text = generate_building(np.random.default_rng(args.seed), height=args.height, width=args.width,
                             rooms=args.rooms, hallways=args.hallways, exits=args.exits, fires=args.fires,
                             slip=args.slip, name=args.name)
    if args.output:
        write_building(text, args.output)
    else:
        sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
