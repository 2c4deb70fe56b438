"""What the world views draw with: the map views' shared glyphs, the window of a map shown, its
cells drawn as text rows, and the lines of a drawing stacked into one :class:`~rich.text.Text`.

The glyphs are ``(glyph, style)`` pairs the map views (evacuation, navigation, fire rescue,
cleaning) share: walls, the one who walks the map (in red once hurt), fire, the believed plan and
the trail; with the title's style and the map rows kept before the title goes.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

from rich.text import Text

from coachbot.tui.zoom import cell_rows

Cell = tuple[int, int]
Glyph = tuple[str, str]

WALL = ("█", "grey50")
AGENT = ("@", "bold bright_yellow")
AGENT_HURT = ("@", "bold bright_white on red")
FIRE = ("F", "bold bright_red")
PLAN = ("·", "bold cyan")
TRAIL = (".", "yellow")
TITLE_STYLE = "bold"
#: Below this many map rows (or the whole map, if smaller) the title goes, then the legend.
MIN_MAP_ROWS = 5


def window(size: int, shown: int, centre: int) -> int:
    """First index of a window of ``shown`` out of ``size`` centred on ``centre``, kept on the map.

    Example:
        >>> window(40, 10, 2), window(40, 10, 20), window(40, 10, 39)
        (0, 15, 30)
    """
    return max(0, min(centre - shown // 2, size - shown))


def map_rows(r0: int, rows: int, c0: int, cols: int, cell_width: int, cell_height: int,
             glyph_at: Callable[[Cell], Glyph | None], wall: Glyph = WALL) -> list[Text]:
    """The text rows of the ``rows`` x ``cols`` window of a map from cell ``(r0, c0)``: ``cell_height``
    rows a map row (2 with zoomed cells), each cell ``cell_width`` columns of the glyph and style
    ``glyph_at(cell)`` gives, or of ``wall`` filling the cell where it gives None."""
    lines: list[Text] = []
    for r in range(r0, r0 + rows):
        texts = [Text() for _ in range(cell_height)]
        for c in range(c0, c0 + cols):
            glyph = glyph_at((r, c))
            if glyph is None:
                parts, style = cell_rows(wall[0], cell_width, cell_height, fill=True), wall[1]
            else:
                parts, style = cell_rows(glyph[0], cell_width, cell_height), glyph[1]
            for text, part in zip(texts, parts):
                text.append(part, style)
        lines.extend(texts)
    return lines


def stack(lines: Sequence[Text], width: int | None = None) -> Text:
    """``lines`` one under the other, each cut to ``width`` columns when given, in a Text that
    neither wraps nor ends in a newline."""
    out = Text(no_wrap=True, overflow="crop", end="")
    for i, line in enumerate(lines):
        if width is not None:
            line.truncate(width)
        if i:
            out.append("\n")
        out.append_text(line)
    return out
