"""The tabletop world view: the table from above, with the cup's run animated one pose per step.

:func:`render_tabletop` is a pure function from a :class:`~coachbot.scenarios.tabletop.session.TabletopView`
snapshot to a Rich :class:`~rich.text.Text` no larger than the size it is given. The table is
drawn from above, the user's side at the top: the path so far (``*``), the rest of the plan
(``o``), the cup (``c``: green upright, yellow tilted, red tipped past the spill angle),
the bowl ``B`` (``b`` where it stood during training), the laptop ``L`` and you ``U``. Under the
table, gauges show the cup's height, its tilt against the spill angle, and its distance to you;
then the run's state and the constraints in force. With little room the legend goes first, then
the gauges; the table always stays. With much room (the whole view fits with 4x2 characters per
table cell, :mod:`coachbot.tui.zoom`) the table is drawn that big.

The widget pauses autoplay and opens the input line whenever the coach asks a question, and
resumes autoplay when a repaired run starts (leaving the focus in the input), so a user only has
to answer.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from rich.console import RenderableType
from rich.text import Text

from coachbot.dialogue.templates import Templates, load_templates
from coachbot.scenarios.tabletop.session import TabletopView
from coachbot.tui.drawing import stack
from coachbot.tui.world import WorldView
from coachbot.tui.zoom import ZOOMED, cell_rows, zoomed

CUP_OK, CUP_TILTED, CUP_SPILLING = "bold bright_green", "bold yellow", "bold bright_white on red"
TRAIL = ("*", "yellow")
PLAN = ("o", "cyan")
EMPTY = ("·", "grey35")
BORDER = "grey50"
GLYPHS = {"disc": ("B", "bold bright_blue"), "box": ("L", "bold magenta"), "person": ("U", "bold bright_cyan")}
GHOST = ("b", "blue")
BAR = 10
#: Rows of text besides the table cells: title, the person's row, two borders, state (2), gauges
#: (3), legend (2) at most; what the widget allows for when it asks for the zoomed width.
OTHER_ROWS = 11


@lru_cache(maxsize=1)
def _labels() -> Templates:
    return load_templates("tabletop_view")


def line(key: str, **fields) -> str:
    """A label of ``dialogues/tabletop_view.toml`` (one variant each: no randomness spent)."""
    return _labels().render(key, np.random.default_rng(0), **fields).text


def _cells(view: TabletopView) -> tuple[int, int]:
    w = view.domain.world
    return int(w.width // w.cell), int(w.depth // w.cell)


def _cell_of(view: TabletopView, x: float, y: float) -> tuple[int, int]:
    """(column, row) of a table point, row 0 at the far (user's) side."""
    w = view.domain.world
    cols, rows = _cells(view)
    return min(cols - 1, max(0, int(x // w.cell))), rows - 1 - min(rows - 1, max(0, int(y // w.cell)))


def _cup_style(view: TabletopView, tilt: float) -> str:
    w = view.domain.world
    if tilt > w.spill_angle:
        return CUP_SPILLING
    return CUP_OK if tilt <= w.upright_tolerance else CUP_TILTED


def _table(view: TabletopView, zoom: bool = False) -> list[Text]:
    w = view.domain.world
    cw, ch = ZOOMED if zoom else (2, 1)
    cols, rows = _cells(view)
    grid = [[EMPTY for _ in range(cols)] for _ in range(rows)]
    marks: dict[tuple[int, int], tuple[str, str]] = {}
    for thing in w.things.values():
        if thing.kind in ("disc", "box"):
            if thing.was_at is not None:
                marks[_cell_of(view, *thing.was_at)] = GHOST
            marks[_cell_of(view, *thing.at)] = GLYPHS[thing.kind]
    for i, (x, y, _, _) in enumerate(view.poses):
        c = _cell_of(view, x, y)
        grid[c[1]][c[0]] = TRAIL if i < view.frame else PLAN
    for (c, r), glyph in marks.items():
        grid[r][c] = glyph
    if view.poses:
        x, y, _, tilt = view.poses[view.frame]
        c, r = _cell_of(view, x, y)
        grid[r][c] = ("c", _cup_style(view, tilt))
    top = Text(" " * (cw * cols + 2))
    for thing in w.things.values():  # people sit beyond the far edge
        if thing.kind == "person":
            col = 1 + cw * _cell_of(view, thing.at[0], min(thing.at[1], w.depth - 1))[0] + (cw == ZOOMED[0])
            top = Text.assemble(" " * col, GLYPHS["person"], " " * (cw * cols + 1 - col))
    out = [top, Text("┌" + "─" * (cw * cols) + "┐", style=BORDER)]
    for row in grid:
        texts = [Text("│", style=BORDER) for _ in range(ch)]
        for glyph, style in row:
            for t, part in zip(texts, cell_rows(glyph, cw, ch)):
                t.append(part, style)
        for t in texts:
            t.append("│", style=BORDER)
        out.extend(texts)
    out.append(Text("└" + "─" * (cw * cols) + "┘", style=BORDER))
    return out


def _gauges(view: TabletopView, max_width: int | None = None) -> list[Text]:
    if not view.poses:
        return [Text(line("tabletop_no_plan"), style="dim")]
    w = view.domain.world
    _, _, z, tilt = view.poses[view.frame]
    top = max(w.tilts) or 1.0
    filled = int(round(BAR * tilt / top))
    spill = int(round(BAR * w.spill_angle / top))
    bar = Text("[")
    for i in range(BAR):
        bar.append("█" if i < filled else ("┊" if i == spill else "░"), _cup_style(view, tilt) if i < filled else "grey50")
    bar.append("]")
    tilt_line = Text.assemble(line("tabletop_tilt_label"), bar, " ", line("tabletop_tilt", tilt=f"{tilt:g}",
                                                                          spill=f"{w.spill_angle:g}"))
    if max_width is not None and tilt_line.cell_len > max_width:  # too narrow: the words, not the bar, go short
        tilt_line = Text.assemble(line("tabletop_tilt_label"), bar, " ", f"{tilt:g}°/{w.spill_angle:g}°")
    return [Text(line("tabletop_height", z=f"{z:g}")), tilt_line,
            Text(line("tabletop_distance", distance=f"{view.distances[view.frame]:.0f}"))]


def _state(view: TabletopView) -> list[Text]:
    n = len(view.poses)
    head = line("tabletop_round", round=view.round, step=view.frame + 1 if n else 0, steps=n)
    if view.played:
        head += " · " + (line("tabletop_failed", kind=view.failure.kind.replace("_", " ")) if view.failure
                         else line("tabletop_ok"))
    out = [Text(head, style="bold" if view.played else "")]
    if view.constraints:
        out.append(Text(line("tabletop_constraints", constraints=", ".join(view.constraints)), style="cyan"))
    return out


def _legend(view: TabletopView, max_width: int) -> list[Text]:
    """The legend of what is on this table, wrapped to ``max_width`` (items are never split)."""
    kinds = {t.kind for t in view.domain.world.things.values()}
    ghost = any(t.was_at is not None for t in view.domain.world.things.values())
    items = [("c", CUP_OK, "legend_cup"), ("B", GLYPHS["disc"][1], "legend_bowl", "disc"),
             (GHOST[0], GHOST[1], "legend_bowl_was", ghost), ("L", GLYPHS["box"][1], "legend_laptop", "box"),
             ("U", GLYPHS["person"][1], "legend_you", "person"), (TRAIL[0], TRAIL[1], "legend_path"),
             (PLAN[0], PLAN[1], "legend_plan")]
    out, cur = [], Text()
    for glyph, style, key, *when in items:
        if when and (when[0] is False or (isinstance(when[0], str) and when[0] not in kinds)):
            continue
        item = Text.assemble((glyph, style), " ", line(key))
        if cur.cell_len and cur.cell_len + 2 + item.cell_len > max_width:
            out.append(cur)
            cur = Text()
        if cur.cell_len:
            cur.append("  ")
        cur.append_text(item)
    if cur.cell_len:
        out.append(cur)
    return out


def render_tabletop(view: TabletopView, *, max_width: int, max_height: int) -> Text:
    """Draw ``view`` in at most ``max_width`` columns and ``max_height`` rows (see the module docstring)."""
    if max_width < 1 or max_height < 1:
        return Text("")
    title = Text(f"{view.domain.name}", style="bold")
    extras = [_state(view), _gauges(view, max_width), _legend(view, max_width)]
    cols, rows = _cells(view)
    table = _table(view, zoom=zoomed(cols, rows, max_width - 2, max_height, lambda _: 4 + sum(map(len, extras))))
    lines = [title] + table
    for block in extras:
        if len(lines) + len(block) <= max_height:
            lines += block
    if len(lines) > max_height:  # too short even for the table: keep its top part
        lines = lines[1:][:max_height] if max_height < len(table) + 1 else lines[:max_height]
    return stack(lines, max_width)


class TabletopWorldView(WorldView):
    """The tabletop widget; keeps autoplay out of the way of the coach's questions."""

    def __init__(self, session, **kwargs):
        super().__init__(session, **kwargs)
        self._phase = None

    def render_world(self, width: int, height: int) -> RenderableType:
        return render_tabletop(self.snapshot, max_width=width, max_height=height)

    def refresh_view(self, snapshot: TabletopView) -> None:
        super().refresh_view(snapshot)
        phase, before = snapshot.phase, self._phase
        self._phase = phase
        app = self.app
        if phase == "asking" and before != "asking":
            if getattr(app, "playing", False):
                app.action_toggle_play()
            app.call_after_refresh(app.action_talk)
        elif phase == "watching" and before == "asking" and not getattr(app, "playing", True):
            # Focus stays where it is (the chat input, just answered): moving it to the map would
            # take the person's next typed line as map keys ("q" quits, space pauses).
            app.action_toggle_play()

    def get_content_width(self, container, viewport) -> int:
        w = self.session.domain.world  # the table's fixed size (the snapshot may not exist yet)
        cols, rows = int(w.width // w.cell), int(w.depth // w.cell)
        if zoomed(cols, rows, viewport.width * 2 // 5 - 2, container.height, lambda _: OTHER_ROWS):
            return ZOOMED[0] * cols + 2
        return max(2 * cols + 2, 36)
