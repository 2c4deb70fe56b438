"""World views of the search games (minesweeper, treasure): heatmap, arrows, or both.

:func:`render_search` is a pure function from a :class:`~coachbot.scenarios.search_games.session.SearchView`
to a Rich :class:`~rich.text.Text` no larger than the size it is given.

- The heatmap (``heatmap`` and ``combined`` guidance, and every environment-based justification)
  colours each square's background on a *logarithmic* scale from dark purple (unlikely) to bright
  yellow (likely), through the viridis blues and greens: decisions hinge on telling 1% from 5%
  far more than 90% from 95% (5.4.2).
- Arrows (``arrow``, ``combined`` and the treasure ``path``) mark the suggested route, with an
  ``X`` where the suggested goal action is.
- During a justification the old path is drawn in grey and the new one in colour; a global
  environment justification alternates the old and the new heatmap (``phase`` 0 shows then,
  1 now; the widget flips it every 1.5 s, as in the thesis) with both goal squares' probabilities
  under the map.

Small maps use two columns per square. A map larger than the space shows a window centred on
the human.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
from rich.console import RenderableType
from rich.text import Text

from coachbot.dialogue.templates import Templates, load_templates
from coachbot.registry import spec
from coachbot.scenarios.search_games.session import SearchView
from coachbot.tui.drawing import map_rows, stack, window
from coachbot.tui.world import WorldView
from coachbot.tui.zoom import ZOOMED, cell_size, natural_width

#: viridis at 0, 1/4, 1/2, 3/4, 1: dark purple -> blue -> teal -> green -> bright yellow.
VIRIDIS = ((68, 1, 84), (59, 82, 139), (33, 145, 140), (94, 201, 98), (253, 231, 37))
LOG_FLOOR = 1e-3  # probabilities at or below this get the darkest colour
ARROWS = {"north": "↑", "south": "↓", "east": "→", "west": "←"}
WALL = ("█", "grey35")
HUMAN = ("@", "bold bright_white")
DRONE = ("D", "bold bright_cyan")
GOAL = ("X", "bold bright_red")
OLD_PATH = ("·", "grey58")
NEW_PATH_STYLE = "bold bright_green"
SETTLED = {"hit": ("✓", "bold green"), "miss": ("○", "grey70"), "boom": ("*", "bold red")}
REVEALED = ("!", "bold magenta")
#: An open square with no heatmap behind it (arrow guidance): without a mark the field has no visible edge.
FLOOR = (".", "grey37")


@lru_cache(maxsize=1)
def _words() -> Templates:
    return load_templates("search")


def _w(key: str, **fields) -> str:
    return _words().fixed(key, **fields)


def heat_colour(p: float) -> str:
    """The background colour of probability ``p`` on the log purple-to-yellow scale.

    Example:
        >>> heat_colour(0.0), heat_colour(1.0)
        ('rgb(68,1,84)', 'rgb(253,231,37)')
    """
    if not p or p != p or p <= LOG_FLOOR:
        t = 0.0
    else:
        t = min(1.0, math.log10(p / LOG_FLOOR) / math.log10(1.0 / LOG_FLOOR))
    x = t * (len(VIRIDIS) - 1)
    i = min(int(x), len(VIRIDIS) - 2)
    f = x - i
    a, b = VIRIDIS[i], VIRIDIS[i + 1]
    r, g, bl = (round(a[k] + f * (b[k] - a[k])) for k in range(3))
    return f"rgb({r},{g},{bl})"


def _path_arrows(path: tuple, goal) -> dict:
    marks = {}
    for a, b in zip(path, path[1:]):
        d = (b[0] - a[0], b[1] - a[1])
        marks[a] = {(-1, 0): "↑", (1, 0): "↓", (0, 1): "→", (0, -1): "←"}.get(d, "·")
    if goal is not None:
        marks[goal] = GOAL[0]
    return marks


def render_search(view: SearchView, *, max_width: int, max_height: int, phase: int = 1) -> Text:
    """Draw ``view`` in at most ``max_width`` x ``max_height`` cells (``phase``: see the module docstring)."""
    if max_width < 1 or max_height < 1:
        return Text("")
    h, w = view.passable.shape
    just = view.justification
    env = just is not None and just.kind.endswith("environment")
    show_heat = view.guidance in ("heatmap", "combined") or env
    show_path = view.guidance != "heatmap" or just is not None
    heat = view.pmf
    if just is not None and just.show_heatmaps and phase == 0 and view.old_pmf is not None:
        heat = view.old_pmf
    extra: list[Text] = []
    title = Text(_w("view_title", name=view.name, turn=view.turn, turns=view.max_turns, found=view.found,
                    lost_part=f" · lost {view.lost}" if _detonates(view) else ""), style="bold")
    if title.cell_len > max_width:
        title = Text(_w("view_title_short", turn=view.turn, turns=view.max_turns, found=view.found,
                        lost_part=f" *{view.lost}" if _detonates(view) else ""), style="bold")
    if just is not None and just.show_heatmaps:
        title.append(f" · {_w('view_then') if phase == 0 and view.old_pmf is not None else _w('view_now')}",
                     style="bold yellow")
    if env:
        n = just.numbers
        extra.append(Text(_w("view_goals", old_then=_pct(n["old_then"]), old_now=_pct(n["old_now"]),
                             new_now=_pct(n["new_now"]))))
    extra += _legend(view, show_heat, just is not None, max_width)
    cw, ch = cell_size(w, h, max_width, max_height, lambda _: 1 + len(extra))
    cols = min(w, max_width // cw)
    rows = min(h, (max_height - 1 - len(extra)) // ch)
    show_title = True
    if rows < min(h, 3):
        extra, rows = [], min(h, max_height - 1)
    if rows < min(h, 3):
        show_title, rows = False, min(h, max_height)
    r0, c0 = window(h, rows, view.human[0]), window(w, cols, view.human[1])
    new_marks = _path_arrows(view.path, view.goal) if show_path else {}
    old_cells = set(just.old_path) if just is not None else set()
    drones = set(view.drones)
    revealed = set(view.revealed)
    lines: list[Text] = [title.copy()] if show_title else []
    if show_title:
        lines[0].truncate(max_width)

    def glyph_at(cell: tuple[int, int]) -> tuple[str, str] | None:
        if not view.passable[cell]:
            return None
        glyph, style = (" ", "") if show_heat else FLOOR
        if cell in view.settled:
            glyph, style = SETTLED[view.settled[cell]]
        if cell in revealed:
            glyph, style = REVEALED
        if cell in old_cells and cell not in new_marks:
            glyph, style = OLD_PATH
        if cell in new_marks:
            glyph = new_marks[cell]
            style = GOAL[1] if glyph == GOAL[0] else NEW_PATH_STYLE
        if cell in drones:
            glyph, style = DRONE
        if cell == view.human:
            glyph, style = HUMAN
        if show_heat:
            style = f"{style} on {heat_colour(float(heat[cell]))}".strip()
        return glyph, style

    lines.extend(map_rows(r0, rows, c0, cols, cw, ch, glyph_at, WALL))
    lines += extra[: max(0, max_height - len(lines))]
    return stack(lines, max_width)


def _detonates(view: SearchView) -> bool:
    """Whether the view's targets go off (the registry's ``detonates``: minesweeper's mines)."""
    entry = spec(view.scenario)
    return entry is not None and entry.detonates


def _pct(p: float) -> str:
    v = 100.0 * float(p)
    return "<1" if 0 < v < 0.5 else f"{v:.0f}"


def _legend(view: SearchView, heat: bool, justified: bool, width: int) -> list[Text]:
    goal = "defuse" if _detonates(view) else "dig"
    items = [(HUMAN[0], HUMAN[1], _w("legend_you")), (DRONE[0], DRONE[1], _w("legend_drone"))]
    if view.guidance != "heatmap" or justified:
        items.append((GOAL[0], GOAL[1], _w("legend_goal", goal=goal)))
    if justified:
        items.append((OLD_PATH[0], OLD_PATH[1], _w("legend_old_path")))
    items.append((SETTLED["hit"][0], SETTLED["hit"][1], _w("legend_hit")))
    if "miss" in view.settled.values():  # every mark on the map is in the legend
        items.append((SETTLED["miss"][0], SETTLED["miss"][1], _w("legend_miss")))
    if _detonates(view):
        items.append((SETTLED["boom"][0], SETTLED["boom"][1], _w("legend_boom")))
    if view.revealed:
        items.append((REVEALED[0], REVEALED[1], _w("legend_revealed")))
    lines, cur = [], Text()
    if heat:
        cur.append("  ", f"on {heat_colour(0.0)}")
        cur.append("  ", f"on {heat_colour(0.03)}")
        cur.append("  ", f"on {heat_colour(1.0)}")
        cur.append(f" {_w('legend_heat')}")
    for glyph, style, label in items:
        item = Text.assemble((glyph, style), " ", label)
        if cur.cell_len and cur.cell_len + 2 + item.cell_len > width:
            lines.append(cur)
            cur = Text()
        if cur.cell_len:
            cur.append("  ")
        cur.append_text(item)
    if cur.cell_len:
        lines.append(cur)
    return lines


class SearchWorldView(WorldView):
    """The minesweeper / treasure map widget; flips old and new heatmaps every 1.5 s during a global
    environment justification."""

    FLIP_SECONDS = 1.5

    def __init__(self, session, **kwargs):
        super().__init__(session, **kwargs)
        self.phase = 1

    def on_mount(self) -> None:
        self.set_interval(self.FLIP_SECONDS, self._flip)

    def _flip(self) -> None:
        if not self.ready:
            return
        view = self.snapshot
        if view.justification is not None and view.justification.show_heatmaps:
            self.phase = 1 - self.phase
            self.refresh()
        elif self.phase != 1:
            self.phase = 1
            self.refresh()

    def render_world(self, width: int, height: int) -> RenderableType:
        return render_search(self.snapshot, max_width=width, max_height=height, phase=self.phase)

    def get_content_width(self, container, viewport) -> int:
        """Four, two or one column per cell, whatever fits in half the screen (:mod:`coachbot.tui.zoom`)."""
        width, height = int(self.session.domain.width), int(self.session.domain.height)

        def other_rows(cols: int) -> int:  # title and legend as drawn at that width, + 1 for a justification line
            if self.snapshot is None:
                return container.height  # not started yet: no zoom until the first snapshot
            drawn = render_search(self.snapshot, max_width=cols, max_height=container.height * 4)
            return drawn.plain.count("\n") + 1 - ZOOMED[1] * height + 1

        return max(natural_width(width, height, viewport.width, container.height, other_rows), 24)


__all__ = ["SearchWorldView", "heat_colour", "render_search", "np"]
