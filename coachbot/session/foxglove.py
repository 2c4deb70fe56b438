"""Foxglove's own message types in the session log: the dialogue as ``foxglove.Log``, the world as ``foxglove.Grid``.

Viewers (Foxglove, Lichtblick) show these without a plugin: the Log panel lists every line said,
the 3D panel draws the grids. They sit beside the ``/coachbot/*`` event topics, which stay the
log's source of truth (replay reads only those); everything here is derived from the events and the
session's :meth:`view` snapshot after each turn.

Topics (see docs/logs.md):

- ``/dialogue`` (``foxglove.Log``): one message per line said, ``name`` ``coach``, ``user`` or
  ``system``, level INFO, the text as ``message``.
- ``/world`` (``foxglove.Grid``): the scenario's map after the turn (evacuation, navigation, fire
  rescue, minesweeper, treasure) or the Sudoku board. Fields ``red``, ``green``, ``blue``,
  ``alpha`` (UINT8; the 3D panel's "RGBA (separate fields)" colour mode) and ``kind`` (UINT8, a
  code from :data:`KINDS`: wall, fire, exit, person, ...).
- ``/belief`` (``foxglove.Grid``): the search games' probability map (the shared PMF the coach
  plans on) with a FLOAT32 ``probability`` field and the same four colour fields (a heat colour
  scaled to the map's largest probability; walls dark).

A grid is written only when it changed since the last one on its topic (a viewer shows the latest
message before the playhead). Map row 0 is the top row: grid rows run upwards (+y) from the
pose's corner, so the data holds the map's rows bottom first, and a top-down view shows the map
as the TUI does. One cell is 1 m; the frame is ``map``.

The schemas are Foxglove's published JSON Schemas (``@foxglove/schemas`` 2.1.0, MIT), vendored in
``coachbot/session/schemas/``.
"""

from __future__ import annotations

import base64
import json
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources
from typing import Any

import numpy as np

from coachbot.session.events import Event

LOG_TOPIC = "/dialogue"
WORLD_TOPIC = "/world"
BELIEF_TOPIC = "/belief"
LOG_SCHEMA = "foxglove.Log"
GRID_SCHEMA = "foxglove.Grid"
FRAME_ID = "map"

#: foxglove.LogLevel
INFO = 2
#: foxglove.NumericType
UINT8, FLOAT32 = 1, 7

#: The ``kind`` field of ``/world`` grids.
KINDS: dict[str, int] = {
    "floor": 0, "wall": 1, "fire": 2, "exit": 3, "person": 4, "plan": 5, "trail": 6, "goal": 7, "stairs": 8,
    "victims": 9, "believed": 10, "told": 11, "drone": 12, "hit": 13, "miss": 14, "boom": 15, "target": 16,
    "coloured": 17, "empty": 18, "fixed": 19, "human": 20, "robot": 21, "staged": 22,
}

RGBA = tuple[int, int, int, int]
#: Colours of the cell kinds (colour words of the domains have their own, :data:`COLOUR_WORDS`).
PALETTE: dict[str, RGBA] = {
    "floor": (235, 235, 230, 255), "wall": (60, 60, 66, 255), "fire": (230, 50, 30, 255), "exit": (40, 180, 70, 255),
    "person": (255, 200, 0, 255), "plan": (90, 200, 230, 255), "trail": (245, 225, 150, 255),
    "goal": (30, 150, 60, 255), "stairs": (170, 170, 170, 255), "victims": (120, 200, 120, 255),
    "believed": (250, 240, 110, 255), "told": (255, 255, 255, 255), "drone": (150, 90, 220, 255),
    "hit": (40, 180, 70, 255), "miss": (200, 200, 200, 255), "boom": (230, 50, 30, 255),
    "target": (255, 130, 0, 255), "empty": (225, 225, 225, 255),
}
COLOUR_WORDS: dict[str, tuple[int, int, int]] = {
    "red": (220, 40, 40), "orange": (255, 140, 0), "yellow": (240, 215, 40), "green": (60, 170, 60),
    "blue": (40, 90, 220), "purple": (140, 60, 180), "violet": (140, 60, 180), "pink": (240, 130, 180),
    "brown": (140, 90, 40), "grey": (128, 128, 128), "gray": (128, 128, 128), "silver": (190, 190, 190),
    "white": (250, 250, 250), "black": (20, 20, 20), "cyan": (40, 200, 220), "teal": (0, 128, 128),
}
_UNKNOWN_COLOUR = (128, 128, 128)
_FIELDS_RGBA = [{"name": n, "offset": i, "type": UINT8} for i, n in enumerate(("red", "green", "blue", "alpha"))]
_FIELDS_WORLD = [*_FIELDS_RGBA, {"name": "kind", "offset": 4, "type": UINT8}]
_FIELDS_BELIEF = [*_FIELDS_RGBA, {"name": "probability", "offset": 4, "type": FLOAT32}]
#: Heat colours from 0 to the largest probability (dark blue, purple, orange, yellow).
_HEAT = ((0.0, (20, 20, 90)), (0.35, (120, 40, 140)), (0.7, (240, 110, 40)), (1.0, (255, 235, 60)))


@lru_cache(maxsize=None)
def schema_bytes(name: str) -> bytes:
    """The vendored JSON Schema of ``name`` (``foxglove.Log``, ``foxglove.Grid``) as written to the log."""
    text = resources.files("coachbot.session").joinpath("schemas", f"{name}.json").read_bytes()
    return json.dumps(json.loads(text), separators=(",", ":")).encode()


def timestamp(log_time_ns: int) -> dict[str, int]:
    sec, nsec = divmod(int(log_time_ns), 1_000_000_000)
    return {"sec": sec, "nsec": nsec}


def _dumps(obj: dict[str, Any]) -> bytes:
    return json.dumps(obj, separators=(",", ":"), ensure_ascii=False).encode()


def log_message(name: str, text: str, log_time_ns: int, *, level: int = INFO) -> bytes:
    """A ``foxglove.Log`` message: ``name`` says who (coach, user, system)."""
    return _dumps({"timestamp": timestamp(log_time_ns), "level": level, "message": text, "name": name,
                   "file": "", "line": 0})


def dialogue_lines(events: Iterable[Event]) -> list[tuple[str, str]]:
    """``(who, text)`` for every line said in ``events``: coach utterances, typed user lines, system messages."""
    out = []
    for e in events:
        if e.kind == "coach_utterance":
            out.append(("coach", str(e.data.get("text", ""))))
        elif e.kind == "user_turn" and e.data.get("kind") == "say":
            out.append(("user", str(e.data.get("text", ""))))
        elif e.kind == "system_message":
            out.append(("system", str(e.data.get("text", ""))))
    return out


# --------------------------------------------------------------------------- grids
class Canvas:
    """An ``H x W`` map of cell kinds and colours, later packed as a ``foxglove.Grid``.

    :attr:`cells` is ``[H, W, 5]`` UINT8: red, green, blue, alpha, kind (map row 0 first).
    """

    def __init__(self, height: int, width: int, fill: str = "floor"):
        self.height, self.width = height, width
        self.cells = np.empty((height, width, 5), dtype=np.uint8)
        self.cells[:, :] = (*PALETTE[fill], KINDS[fill])

    @classmethod
    def of_terrain(cls, terrain: Sequence[str]) -> "Canvas":
        """Floor, with walls where the map has ``#``."""
        canvas = cls(len(terrain), len(terrain[0]) if terrain else 0)
        canvas.fill(_chars(terrain) == "#", "wall")
        return canvas

    def fill(self, mask: np.ndarray, kind: str, rgba: RGBA | None = None) -> None:
        """Set every cell where ``mask`` (``[H, W]`` bool) is true."""
        self.cells[mask] = (*(rgba if rgba is not None else PALETTE[kind]), KINDS[kind])

    def put(self, cell: Sequence[int], kind: str, rgba: RGBA | None = None) -> None:
        r, c = int(cell[0]), int(cell[1])
        if 0 <= r < self.height and 0 <= c < self.width:
            self.cells[r, c] = (*(rgba if rgba is not None else PALETTE[kind]), KINDS[kind])

    def put_all(self, cells: Iterable[Sequence[int]], kind: str, rgba: RGBA | None = None) -> None:
        for cell in cells:
            self.put(cell, kind, rgba)

    def kind_at(self, cell: Sequence[int]) -> int:
        return int(self.cells[int(cell[0]), int(cell[1]), 4])

    def pack(self) -> "Packed":
        # grid rows go up (+y) from the pose: the map's bottom row first
        return Packed(self.width, 5, _FIELDS_WORLD, self.cells[::-1].tobytes())


def _chars(terrain: Sequence[str]) -> np.ndarray:
    return np.array([list(row) for row in terrain], dtype="<U1").reshape(len(terrain), -1)


@dataclass(frozen=True)
class Packed:
    """A grid's cells packed as a ``foxglove.Grid`` holds them."""

    columns: int
    cell_stride: int
    fields: list[dict[str, Any]]
    data: bytes

    def message(self, log_time_ns: int) -> bytes:
        return grid_message(log_time_ns, self.columns, self.cell_stride, self.fields, self.data)


def grid_message(log_time_ns: int, columns: int, cell_stride: int, fields: list[dict[str, Any]], data: bytes) -> bytes:
    """A ``foxglove.Grid`` in frame ``map`` at the origin, 1 m cells."""
    return _dumps({
        "timestamp": timestamp(log_time_ns), "frame_id": FRAME_ID,
        "pose": {"position": {"x": 0.0, "y": 0.0, "z": 0.0}, "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}},
        "column_count": columns, "cell_size": {"x": 1.0, "y": 1.0}, "row_stride": columns * cell_stride,
        "cell_stride": cell_stride, "fields": fields, "data": base64.b64encode(data).decode("ascii"),
    })


def colour_word(name: str) -> RGBA:
    return (*COLOUR_WORDS.get(name.lower().strip(), _UNKNOWN_COLOUR), 255)


def heat_colours(p: np.ndarray, top: float) -> np.ndarray:
    """``[..., 4]`` UINT8 heat colours of probabilities ``p`` on a scale whose hottest is ``top``."""
    x = np.clip(p / top, 0.0, 1.0) if top > 0 else np.zeros_like(p)
    stops = [x0 for x0, _ in _HEAT]
    out = np.empty((*p.shape, 4), dtype=np.uint8)
    for channel in range(3):
        out[..., channel] = np.rint(np.interp(x, stops, [c[channel] for _, c in _HEAT]))
    out[..., 3] = 255
    return out


def _agent_overlays(canvas: Canvas, view: Any, hurt: bool) -> None:
    """Trail, plan, the cells the coach named, and the agent on top, on free cells."""
    free = (KINDS["floor"], KINDS["coloured"], KINDS["trail"])
    for kind, cells in (("trail", view.trail), ("plan", view.plan)):
        canvas.put_all((cell for cell in cells if canvas.kind_at(cell) in free), kind)
    canvas.put_all(getattr(view, "highlight", ()), "told")
    canvas.put(view.position, "person", PALETTE["fire"] if hurt else None)


def evacuation_world(view: Any) -> Canvas:
    """Walls, fires, exits, the plan the evacuee follows, its trail and the evacuee."""
    b = view.building
    canvas = Canvas.of_terrain(b.terrain)
    canvas.put_all(view.believed_fires, "believed")  # fires the evacuee knows of are drawn as fires below
    canvas.put_all(b.fires, "fire")
    canvas.put_all((e.cell for e in b.exits), "exit")
    _agent_overlays(canvas, view, view.outcome == "fire")
    return canvas


def navigation_world(view: Any) -> Canvas:
    """The coloured cells, goals, the plan, the trail, the cells the coach named and the agent."""
    d = view.domain
    canvas = Canvas.of_terrain(d.terrain)
    chars = _chars(d.terrain)
    canvas.fill(chars == "G", "goal")
    for colour in d.colours:
        canvas.fill(chars == colour.key, "coloured", colour_word(colour.name))
    _agent_overlays(canvas, view, view.outcome == "trap")
    return canvas


def fire_rescue_world(view: Any) -> Canvas:
    """Floors side by side: walls, stairs, the victims' rooms, fires, believed victims, the rescuer."""
    d = view.domain
    canvas = Canvas.of_terrain(d.terrain)
    canvas.fill(_chars(d.terrain) == "=", "stairs")
    victims = {cell for room, floor in d.victims for cell in d.room_cells(room, floor)}
    canvas.put_all(victims, "victims")
    canvas.put_all((cell for cell in view.believed_victims if cell not in victims), "believed")
    canvas.put_all(d.fires, "fire")
    _agent_overlays(canvas, view, view.outcome == "fire")
    return canvas


def sudoku_world(view: Any) -> Canvas:
    """The 6x6 board: each block in its colour (kind fixed, human or robot), the staged block half-transparent."""
    from coachbot.sim.sudoku.rules import EMPTY, SIZE  # noqa: PLC0415

    canvas = Canvas(SIZE, SIZE, "empty")
    colours = [colour_word(name) for name in view.colours]
    for index, value in enumerate(view.board):
        if value == EMPTY:
            continue
        kind = "fixed" if index in view.fixed else "robot" if index in view.robot_cells else "human"
        canvas.put(divmod(index, SIZE), kind, colours[value])
    if view.staged is not None and view.human_cell is not None and view.board[view.human_cell] == EMPTY:
        r, g, b, _ = colours[view.staged]
        canvas.put(divmod(view.human_cell, SIZE), "staged", (r, g, b, 128))
    return canvas


def search_world(view: Any) -> Canvas:
    """Walls, settled squares (hit, miss, boom), the suggested path and goal, drones and the human."""
    h, w = view.passable.shape
    canvas = Canvas(h, w)
    canvas.fill(~np.asarray(view.passable, dtype=bool), "wall")
    canvas.put_all(view.revealed, "target")
    for cell, outcome in view.settled.items():
        canvas.put(cell, outcome if outcome in ("hit", "miss", "boom") else "miss")
    canvas.put_all(view.path, "plan")
    if view.goal is not None:
        canvas.put(view.goal, "goal")
    canvas.put_all(view.drones, "drone")
    canvas.put(view.human, "person")
    return canvas


_BELIEF_CELL = np.dtype([("rgba", np.uint8, 4), ("probability", "<f4")])


def belief_grid(pmf: Any) -> Packed:
    """The probability map (``[H, W]``, NaN on walls) as a grid: heat colours and a FLOAT32 ``probability``."""
    p = np.asarray(pmf, dtype=float)
    walls = np.isnan(p)
    p = np.where(walls, 0.0, p)
    top = float(p.max()) if p.size else 0.0
    cells = np.empty(p.shape, dtype=_BELIEF_CELL)
    cells["probability"] = p
    cells["rgba"] = heat_colours(p, top)
    cells["rgba"][walls] = PALETTE["wall"]
    return Packed(p.shape[1] if p.ndim == 2 else 0, _BELIEF_CELL.itemsize, _FIELDS_BELIEF, cells[::-1].tobytes())


#: View class name -> the function that draws it on a canvas.
WORLDS = {
    "EvacuationView": evacuation_world,
    "NavigationView": navigation_world,
    "FireRescueView": fire_rescue_world,
    "SudokuView": sudoku_world,
    "SearchView": search_world,
}


class FoxgloveTopics:
    """Turns each turn's events and the session's view into Foxglove messages.

    :meth:`messages` returns ``(topic, schema name, message bytes)``; grids only when they
    changed since the last one on their topic.
    """

    def __init__(self) -> None:
        self._last: dict[str, Packed] = {}  # topic -> the last grid written there

    def messages(self, session: Any, events: Sequence[Event], log_time_ns: int) -> list[tuple[str, str, bytes]]:
        out = [(LOG_TOPIC, LOG_SCHEMA, log_message(who, text, log_time_ns)) for who, text in dialogue_lines(events)]
        view_of = getattr(session, "view", None)
        draw = None
        view = None
        if view_of is not None:
            view = view_of()
            draw = WORLDS.get(type(view).__name__)
        if draw is not None:
            self._grid(out, WORLD_TOPIC, draw(view).pack(), log_time_ns)
            pmf = getattr(view, "pmf", None)
            if pmf is not None:
                self._grid(out, BELIEF_TOPIC, belief_grid(pmf), log_time_ns)
        return out

    def _grid(self, out: list, topic: str, packed: Packed, log_time_ns: int) -> None:
        if self._last.get(topic) == packed:
            return
        self._last[topic] = packed
        out.append((topic, GRID_SCHEMA, packed.message(log_time_ns)))
