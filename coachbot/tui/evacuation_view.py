"""The evacuation world view: the building as the coach knows it.

:func:`render_evacuation` is a pure function from an :class:`EvacuationView` snapshot to a Rich
:class:`~rich.text.Text` no larger than the size it is given: walls, floor, every fire (the coach
knows them all), exits (those the evacuee knows bright, the others dim), the evacuee ``@``, its
believed plan, its trail, and the cells of the coach's last warning on a red background.

Small maps draw each cell two characters wide so they look square, or four wide and two tall
when the whole map fits so (:mod:`coachbot.tui.zoom`). A map taller or wider than the space shows a viewport
centred on the evacuee (clamped to the map's edges), so the evacuee and
the cells around it are always on screen. Under the map is a legend, wrapped to the width.
"""

from __future__ import annotations

from rich.console import RenderableType
from rich.text import Text

from coachbot.scenarios.evacuation.session import EvacuationView
from coachbot.tui.drawing import AGENT, AGENT_HURT, FIRE, MIN_MAP_ROWS, PLAN, TITLE_STYLE, TRAIL, map_rows, stack, window
from coachbot.tui.lines import line
from coachbot.tui.world import WorldView
from coachbot.tui.zoom import cell_size, natural_width

Cell = tuple[int, int]

# Glyph and style of the exits and of the warned cells (beyond those of coachbot.tui.glyphs: the
# evacuee is the agent, burned once hurt). Highlighted cells get WARNED_BG behind their glyph.
EXIT_KNOWN = ("E", "bold bright_green")
EXIT_UNKNOWN = ("E", "dim green")
WARNED = ("░", "red")
WARNED_BG = "on dark_red"


def _cell_glyph(view: EvacuationView, cell: Cell, exits_by_cell: dict[Cell, str], fires: frozenset[Cell],
                plan: frozenset[Cell], trail: frozenset[Cell]) -> tuple[str, str]:
    """Glyph and style of ``cell`` (walls are handled by the caller)."""
    if cell == view.position:
        return AGENT_HURT if view.outcome == "fire" else AGENT
    if cell in fires:
        return FIRE
    exit_id = exits_by_cell.get(cell)
    if exit_id is not None:
        return EXIT_KNOWN if exit_id in view.known_exits else EXIT_UNKNOWN
    if cell in plan:
        return PLAN
    if cell in trail:
        return TRAIL
    if cell in view.highlight:
        return WARNED
    return (" ", "")


def _legend_items() -> list[tuple[str, str, str]]:
    return [
        (AGENT[0], AGENT[1], line("legend_evacuee")),
        (EXIT_KNOWN[0], EXIT_KNOWN[1], line("legend_exit")),
        (EXIT_UNKNOWN[0], EXIT_UNKNOWN[1], line("legend_unknown_exit")),
        (FIRE[0], FIRE[1], line("legend_fire")),
        (PLAN[0], PLAN[1], line("legend_plan")),
        (TRAIL[0], TRAIL[1], line("legend_trail")),
        (WARNED[0], f"{WARNED[1]} {WARNED_BG}", line("legend_warned")),
    ]


def legend_lines(max_width: int) -> list[Text]:
    """The legend, wrapped into lines of at most ``max_width`` cells (items are never split)."""
    lines: list[Text] = []
    current = Text()
    for glyph, style, label in _legend_items():
        item = Text.assemble((glyph, style), " ", label)
        if item.cell_len > max_width:
            item.truncate(max_width)
        gap = 2 if current.cell_len else 0
        if current.cell_len and current.cell_len + gap + item.cell_len > max_width:
            lines.append(current)
            current = Text()
            gap = 0
        if gap:
            current.append(" " * gap)
        current.append_text(item)
    if current.cell_len:
        lines.append(current)
    return lines


def crop_sign(r0: int, rows: int, height: int, c0: int, cols: int, width: int) -> str:
    """What part of a cropped map is shown, counted from 1: "rows 3-20/40 cols 1-18/40 (scrolls)"."""
    parts = []
    if rows < height:
        parts.append(f"rows {r0 + 1}-{r0 + rows}/{height}")
    if cols < width:
        parts.append(f"cols {c0 + 1}-{c0 + cols}/{width}")
    return " ".join(parts) + " ↕"


def render_evacuation(view: EvacuationView, *, max_width: int, max_height: int) -> Text:
    """Draw ``view`` in at most ``max_width`` columns and ``max_height`` rows.

    Layout, top to bottom: the building's name, the map (or a viewport of it around the evacuee),
    the legend. When space is short the title goes first, then the legend; the map always keeps
    at least one row, with the evacuee on it.
    """
    if max_width < 1 or max_height < 1:
        return Text("")
    b = view.building
    legend = legend_lines(max_width)
    cell_width, cell_height = cell_size(b.width, b.height, max_width, max_height, lambda _: 1 + len(legend))
    cols = min(b.width, max_width // cell_width)
    want = min(b.height, MIN_MAP_ROWS)
    title = True
    rows = min(b.height, max_height - 1 - len(legend))
    if rows < want:
        title = False
        rows = min(b.height, max_height - len(legend))
    if rows < want:
        legend = []
        rows = min(b.height, max_height)
    r0 = window(b.height, rows, view.position[0])
    c0 = window(b.width, cols, view.position[1])

    exits_by_cell = {e.cell: e.id for e in b.exits}
    fires = frozenset(b.fires)
    plan = frozenset(view.plan)
    trail = frozenset(view.trail)
    lines: list[Text] = []
    if title:
        head = Text(b.name, style=TITLE_STYLE)
        if rows < b.height or cols < b.width:  # cropped: say so, and which part is shown
            where = crop_sign(r0, rows, b.height, c0, cols, b.width)
            if head.cell_len + 1 + len(where) > max_width:
                head.truncate(max(0, max_width - len(where) - 2), overflow="ellipsis")
            head.append(" " + where, style="dim")
        head.truncate(max_width, overflow="ellipsis")
        lines.append(head)

    def glyph_at(cell: Cell) -> tuple[str, str] | None:
        if b.is_wall(cell):
            return None
        glyph, style = _cell_glyph(view, cell, exits_by_cell, fires, plan, trail)
        if cell in view.highlight:
            style = f"{style} {WARNED_BG}".strip()
        return glyph, style

    lines.extend(map_rows(r0, rows, c0, cols, cell_width, cell_height, glyph_at))
    lines.extend(legend)
    return stack(lines)


class EvacuationWorldView(WorldView):
    """The evacuation map widget: redraws from the ``view()`` snapshot after every turn."""

    def render_world(self, width: int, height: int) -> RenderableType:
        return render_evacuation(self.snapshot, max_width=width, max_height=height)

    def get_content_width(self, container, viewport) -> int:
        """Four, two or one column per cell, whatever fits in half the screen (:mod:`coachbot.tui.zoom`)."""
        b = self.session.building
        natural = natural_width(b.width, b.height, viewport.width, container.height,
                                lambda width: 1 + len(legend_lines(width)))
        return max(natural, 16)
