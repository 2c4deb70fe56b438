"""Fire rescue across floors (thesis 3.2.6.3, tasks 3-4): the domain format, its world and predicates.

A rescuer searches a burning building floor by floor for victims. It goes where victims were
reported and knows nothing of the fires; the coach knows where the victims really are (a good
reward: entering their room rescues them and ends the episode) and where the fires are (a bad one:
walking into fire ends it too), and tells it with SPEAR: "There are victims in the kitchen on the
second floor", "There's fire in the north stairs". The format is documented at the top of
``domains/fire-rescue/three_floors.toml``.

The floors are drawn side by side in one map and joined by stairs (``=`` cells); each floor is a
connected part of the map without its stairs, numbered from the left. Predicates: the floors ("the
second floor"), each room on each floor ("the kitchen on the second floor"), each kind of room
across floors ("the kitchens"), each stairwell ("the north stairs") and each flight of it ("the north
stairs up to the second floor"), the halves and quarters of each floor, and pairwise intersections
("the north half of the second floor"). Places said from where the rescuer is ("upstairs", "the stairs
down") resolve through :func:`floors_around` and :func:`flight_from`.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np
from scipy.ndimage import label

from coachbot.errors import read_text
from coachbot.explain.phrasing import Phrasebook, phrase
from coachbot.explain.predicates import Predicate, PredicateSet, from_columns, with_composites
from coachbot.sim.domain_file import DomainFile, SpearTask, parse_coach, parse_dynamics, parse_scenario
from coachbot.sim.grid_task import Cell, GridBeliefWorld, OnTerrain, RewardMaps, side_predicates
from coachbot.sim.reward_belief import Told

SCENARIO_ID = "fire-rescue"
WALL, FLOOR, START, FIRE, STAIRS = "#", ".", "S", "F", "="
ROOM_KINDS = ("room", "hallway", "stairs")
COMPOSITE_SIZE = 2


@dataclass(frozen=True)
class Room:
    """A kind of room (``kitchen``), marked on the overlay by ``key``; its cells on every floor."""

    key: str
    id: str
    phrase: str
    plural: str
    kind: str
    cells: tuple[Cell, ...]


@dataclass(frozen=True, eq=False)
class FireRescueDomain(SpearTask, OnTerrain):
    """A validated fire-rescue domain file (see :func:`parse_fire_rescue`).

    ``floor_of`` maps every non-stairs passable cell to its floor (1-based, left to right);
    ``victims`` and ``reported`` are ``(room id, floor)`` pairs.
    """

    terrain: tuple[str, ...]
    overlay: tuple[str, ...]
    start: Cell
    fires: tuple[Cell, ...]
    floors: tuple[str, ...]
    floor_of: dict[Cell, int]
    blocks: tuple[tuple[int, int, int, int], ...]
    rooms: tuple[Room, ...]
    victims: tuple[tuple[str, int], ...]
    reported: tuple[tuple[str, int], ...]
    rescue_reward: float
    fire_reward: float
    step_reward: float

    def room(self, room_id: str) -> Room:
        return next(r for r in self.rooms if r.id == room_id)

    def room_cells(self, room_id: str, floor: int) -> list[Cell]:
        return [c for c in self.room(room_id).cells if self.floor_of.get(c) == floor]

    def room_at(self, cell: Cell) -> Room | None:
        ch = self.overlay[cell[0]][cell[1]]
        return next((r for r in self.rooms if r.key == ch), None)


def parse_fire_rescue(text: str, path: str = "<string>") -> FireRescueDomain:
    """Parse and validate a fire-rescue domain file; raise :class:`~coachbot.errors.DomainError` on any problem."""
    doc = DomainFile(text, path)
    doc.top({"scenario", "map", "floors", "rooms", "people", "rewards", "dynamics", "coach", "agent"})
    text_fields = parse_scenario(doc, SCENARIO_ID)
    m = doc.section("map", {"terrain", "rooms"})
    terrain, overlay = m.rows("terrain"), m.rows("rooms")
    if (len(overlay), len(overlay[0])) != (len(terrain), len(terrain[0])):
        m.fail("rooms", f"the rooms overlay is {len(overlay)}x{len(overlay[0])}; it must match the terrain's "
               f"{len(terrain)}x{len(terrain[0])}")
    room_tables = doc.tables("rooms")
    starts, fires = [], []
    for r, row in enumerate(terrain):
        for c, ch in enumerate(row):
            if ch == START:
                starts.append((r, c))
            elif ch == FIRE:
                fires.append((r, c))
            elif ch not in (WALL, FLOOR, STAIRS):
                m.fail_row("terrain", r, f"unknown map character {ch!r} at row {r}, column {c}; expected '#' wall, "
                           "'.' floor, '=' stairs, 'F' fire or 'S' start")
            mark = overlay[r][c]
            if mark not in (".", "#", " "):
                if mark not in room_tables:
                    m.fail_row("rooms", r, f"overlay letter {mark!r} at row {r}, column {c} has no "
                               f"[rooms.{mark}] table")
                if ch == WALL:
                    m.fail_row("rooms", r, f"overlay letter {mark!r} at row {r}, column {c} marks a wall")
    if len(starts) != 1:
        m.fail("terrain", f"the map needs exactly one 'S' (the rescuer's start), found {len(starts)}")
    rooms = []
    for key, _table in room_tables.items():
        sec = doc.section(f"rooms.{key}", {"id", "phrase", "plural", "kind"})
        if len(key) != 1 or not key.isalnum():
            sec.fail("id", f"a room's key must be one letter or digit (its overlay character), got {key!r}")
        cells = tuple((r, c) for r, row in enumerate(overlay) for c, ch in enumerate(row) if ch == key)
        if not cells:
            sec.fail("id", f"room {key!r} is defined but no overlay cell has the letter {key!r}")
        rooms.append(Room(key, sec.string("id"), sec.string("phrase"), sec.string("plural", sec.table.get("phrase")),
                          sec.string("kind", "room", choices=ROOM_KINDS), cells))
    ids = [r.id for r in rooms]
    if len(set(ids)) != len(ids):
        doc.fail("rooms", f"two rooms share the id {sorted(i for i in ids if ids.count(i) > 1)[0]!r}")
    passable = np.array([[ch != WALL for ch in row] for row in terrain])
    # A cell is stairs if the map says '=', or if a stairs room covers it (a fire on the stairs is 'F').
    stairs = np.array([[ch == STAIRS for ch in row] for row in terrain])
    for room in rooms:
        if room.kind == "stairs":
            for cell in room.cells:
                stairs[cell] = True
    components, n_floors = label(passable & ~stairs)
    order = sorted(range(1, n_floors + 1), key=lambda k: int(np.argwhere(components == k)[:, 1].min()))
    floor_of: dict[Cell, int] = {}
    blocks = []
    for number, k in enumerate(order, start=1):
        rc = np.argwhere(components == k)
        floor_of.update({(int(r), int(c)): number for r, c in rc})
        blocks.append((int(rc[:, 0].min()), int(rc[:, 0].max()), int(rc[:, 1].min()), int(rc[:, 1].max())))
    fl = doc.section("floors", {"names"})
    names = fl.strings("names")
    if len(names) != n_floors:
        fl.fail("names", f"the map has {n_floors} floor(s) (parts joined only by '=' stairs), but floors.names "
                f"lists {len(names)}: {list(names)!r}")
    people = doc.section("people", {"victims", "reported"})
    by_id = {r.id: r for r in rooms}
    victims = _places(people, "victims", by_id, floor_of, n_floors, required=True)
    reported = _places(people, "reported", by_id, floor_of, n_floors, required=False)
    rw = doc.section("rewards", {"rescue", "fire", "step"})
    rescue = rw.number("rescue", 100.0, low=0.0, low_open=True)
    fire = rw.number("fire", -100.0, high=0.0, high_open=True)
    step = rw.number("step", -1.0, high=0.0)
    ag = doc.section("agent", {"told_bad", "told_good"}, required=False)
    told_bad = Told(ag.number("told_bad", fire, high=0.0, high_open=True), True)
    told_good = Told(ag.number("told_good", rescue, low=0.0, low_open=True), True)
    return FireRescueDomain(**text_fields, dynamics=parse_dynamics(doc, max_steps=120),
                            coach=parse_coach(doc, default_updates=("positive", "negative")), told_bad=told_bad,
                            told_good=told_good, terrain=terrain, overlay=overlay, start=starts[0], fires=tuple(fires),
                            floors=names, floor_of=floor_of, blocks=tuple(blocks), rooms=tuple(rooms), victims=victims,
                            reported=reported, rescue_reward=rescue, fire_reward=fire, step_reward=step)


def _places(sec, key: str, rooms: dict, floor_of: dict, n_floors: int, *,
            required: bool) -> tuple[tuple[str, int], ...]:
    out = []
    for item in sec.strings(key) if (required or sec.has(key)) else ():
        room_id, _, number = item.partition("@")
        if room_id not in rooms or not number.isdigit() or not 1 <= int(number) <= n_floors:
            sec.fail(key, f"{sec.key(key)}: {item!r} must be '<room id>@<floor 1-{n_floors}>' with a room id from "
                     f"[rooms] ({', '.join(sorted(rooms))})")
        if not any(floor_of.get(c) == int(number) for c in rooms[room_id].cells):
            sec.fail(key, f"{sec.key(key)}: {item!r}: there is no {room_id} on floor {number}")
        out.append((room_id, int(number)))
    if required and not out:
        sec.fail(key, f"{sec.key(key)} must name at least one room with victims")
    return tuple(out)


def load_fire_rescue(path) -> FireRescueDomain:
    from pathlib import Path

    p = Path(path)
    return parse_fire_rescue(read_text(p), str(p))


def fire_rescue_world(domain: FireRescueDomain) -> GridBeliefWorld:
    """True: victims' rooms rescue (+, terminal), fires burn (-, terminal). Believed: the reported rooms rescue."""
    maps = RewardMaps(domain.terrain, WALL)
    for room_id, floor in domain.victims:
        for cell in domain.room_cells(room_id, floor):
            maps.true_enter[cell], maps.true_end[cell] = domain.rescue_reward, True
    for room_id, floor in domain.reported:
        for cell in domain.room_cells(room_id, floor):
            maps.prior_enter[cell], maps.prior_end[cell] = domain.rescue_reward, True
    for cell in domain.fires:
        maps.true_enter[cell], maps.true_end[cell] = domain.fire_reward, True
    return maps.world(domain)


def floor_room_phrase(domain: FireRescueDomain, room: Room, floor: int, templates: Phrasebook) -> str:
    """How to say one room on one floor: "the kitchen on the second floor", "the north stairs up to ..."."""
    key = "fire_stairs_up" if room.kind == "stairs" else "fire_room_on_floor"
    return phrase(key, templates, room=room.phrase, floor=domain.floors[floor - 1])


def fire_rescue_predicates(domain: FireRescueDomain, world: GridBeliefWorld, templates: Phrasebook) -> PredicateSet:
    """Floors, rooms per floor, room kinds, stairs and their flights, halves and quarters, and intersections.

    ``templates`` must hold ``dialogues/fire-rescue.toml`` (and ``spear.toml`` for the joiners).

    Example:
        >>> from coachbot.dialogue.templates import load_templates
        >>> from coachbot.paths import domains_dir
        >>> d = load_fire_rescue(domains_dir() / "fire-rescue" / "three_floors.toml")
        >>> ps = fire_rescue_predicates(d, fire_rescue_world(d), load_templates("spear", "fire-rescue"))
        >>> ps.predicates[ps.index("room:kitchen@2")].phrase
        'the kitchen on the second floor'
    """
    grid = world.grid
    state = {(int(r), int(c)): s for s, (r, c) in enumerate(grid.cells)}
    preds: list[Predicate] = []
    cols: list[np.ndarray] = []

    def add(pred: Predicate, cells) -> None:
        states = sorted({state[c] for c in cells if c in state})
        if states:
            preds.append(pred)
            cols.append(np.asarray(states, dtype=np.int64))

    for number, name in enumerate(domain.floors, start=1):
        add(Predicate(f"floor:{number}", name, kind="area"), [c for c, f in domain.floor_of.items() if f == number])
    for room in domain.rooms:
        kind = "room" if room.kind == "room" else "hallway"  # stairs read as a place, like a hallway
        if room.kind == "stairs":
            flights = _flights(domain, room)
            for upper, cells in sorted(flights.items()):
                add(Predicate(f"flight:{room.id}@{upper}", floor_room_phrase(domain, room, upper, templates),
                              kind=kind), cells)
            add(Predicate(f"rooms:{room.id}", room.phrase, kind=kind), room.cells)
            continue
        floors = sorted({domain.floor_of[c] for c in room.cells if c in domain.floor_of})
        for number in floors:
            add(Predicate(f"room:{room.id}@{number}", floor_room_phrase(domain, room, number, templates), kind=kind),
                domain.room_cells(room.id, number))
        if len(floors) > 1:
            add(Predicate(f"rooms:{room.id}", room.plural, kind=kind), room.cells)
    block_of = np.array([domain.floor_of.get((int(r), int(c)), 0) - 1 for r, c in grid.cells])
    for pred, states in side_predicates(grid.cells, block_of, domain.blocks, place=phrase("fire_each_floor", templates),
                                        templates=templates):
        preds.append(pred)
        cols.append(states)
    return with_composites(from_columns(preds, cols, len(grid.cells)), COMPOSITE_SIZE, templates=templates)


def _flights(domain: FireRescueDomain, room: Room) -> dict[int, list[Cell]]:
    """A stairwell's cells split into flights, keyed by the upper floor each flight reaches."""
    mask = np.zeros((domain.height, domain.width), dtype=bool)
    for r, c in room.cells:
        mask[r, c] = True
    parts, n = label(mask)
    out: dict[int, list[Cell]] = {}
    for k in range(1, n + 1):
        cells = [(int(r), int(c)) for r, c in np.argwhere(parts == k)]
        touching = {domain.floor_of[(r + dr, c + dc)] for r, c in cells for dr, dc in ((1, 0), (-1, 0), (0, 1), (0, -1))
                    if (r + dr, c + dc) in domain.floor_of}
        upper = max(touching) if touching else 0
        if upper:
            out.setdefault(upper, []).extend(cells)
    return out


def floors_around(domain: FireRescueDomain, cell: Cell) -> tuple[int | None, int | None]:
    """The floors below and above ``cell`` (None: there is none that way).

    On a floor f they are f - 1 and f + 1; on a flight of stairs, the two floors the flight joins
    (halfway up, "downstairs" is where it came from and "upstairs" where it is going).

    Example:
        >>> from coachbot.paths import domains_dir
        >>> d = load_fire_rescue(domains_dir() / "fire-rescue" / "three_floors.toml")
        >>> floors_around(d, d.start), floors_around(d, (6, 24)), floors_around(d, (6, 30))
        ((None, 2), (2, 3), (2, None))
    """
    cell = (int(cell[0]), int(cell[1]))
    floor = domain.floor_of.get(cell)
    if floor is not None:
        return (floor - 1 if floor > 1 else None), (floor + 1 if floor < len(domain.floors) else None)
    if domain.terrain[cell[0]][cell[1]] == WALL:
        return None, None
    # On the stairs: the floors the flight (the passable cells on no floor joined to this one) touches.
    seen, todo, touching = {cell}, deque([cell]), set()
    while todo:
        for nxt in _neighbours(domain, todo.popleft()):
            if nxt in domain.floor_of:
                touching.add(domain.floor_of[nxt])
            elif nxt not in seen:
                seen.add(nxt)
                todo.append(nxt)
    return (min(touching), max(touching)) if len(touching) > 1 else (None, None)


def flight_from(domain: FireRescueDomain, cell: Cell, way: str) -> int | None:
    """The flight of stairs leading ``way`` ("up" or "down") from ``cell``, as the upper floor it
    reaches (how flights are keyed: ``flight:<stairwell>@<upper>``); None if no floor lies that way.

    From floor f, up is the flight to f + 1 and down the flight from f - 1 (keyed f); on a flight,
    both are the flight it is on.

    Example:
        >>> from coachbot.paths import domains_dir
        >>> d = load_fire_rescue(domains_dir() / "fire-rescue" / "three_floors.toml")
        >>> flight_from(d, d.start, "up"), flight_from(d, d.start, "down"), flight_from(d, (6, 17), "down")
        (2, None, 2)
    """
    below, above = floors_around(domain, cell)
    if way == "up":
        return above
    if way == "down":
        return None if below is None else below + 1
    raise ValueError(f"way must be 'up' or 'down', got {way!r}")


def stairwell_flights(domain: FireRescueDomain, stairwell: str | None = None) -> dict[str, dict[int, list[Cell]]]:
    """Each stairwell's flights (stairwell id -> upper floor -> cells), or only ``stairwell``'s."""
    return {r.id: _flights(domain, r) for r in domain.rooms
            if r.kind == "stairs" and stairwell in (None, r.id)}


def walking_distance(domain: FireRescueDomain, start: Cell, cells) -> int | None:
    """Steps on the map from ``start`` to the nearest of ``cells`` (walls block, stairs and fire
    don't); None if none can be reached."""
    goal = {(int(r), int(c)) for r, c in cells}
    start = (int(start[0]), int(start[1]))
    seen, todo = {start: 0}, deque([start])
    while todo:
        cell = todo.popleft()
        if cell in goal:
            return seen[cell]
        for nxt in _neighbours(domain, cell):
            if nxt not in seen:
                seen[nxt] = seen[cell] + 1
                todo.append(nxt)
    return None


def _neighbours(domain: FireRescueDomain, cell: Cell) -> list[Cell]:
    """The passable cells next to ``cell`` (north, south, east, west)."""
    r, c = cell
    return [(nr, nc) for nr, nc in ((r - 1, c), (r + 1, c), (r, c + 1), (r, c - 1))
            if 0 <= nr < domain.height and 0 <= nc < domain.width and domain.terrain[nr][nc] != WALL]


def place_of(domain: FireRescueDomain, cell: Cell, templates: Phrasebook) -> str:
    """Where ``cell`` is, in words: its room on its floor, its flight of stairs, or just its floor."""
    room = domain.room_at(cell)
    floor = domain.floor_of.get(tuple(cell))
    if room is not None and room.kind == "stairs":
        upper = next((u for u, cells in _flights(domain, room).items() if tuple(cell) in cells), None)
        return floor_room_phrase(domain, room, upper, templates) if upper else room.phrase
    if room is not None and floor is not None:
        return floor_room_phrase(domain, room, floor, templates)
    if floor is not None:
        return domain.floors[floor - 1]
    return phrase("fire_nowhere", templates)
