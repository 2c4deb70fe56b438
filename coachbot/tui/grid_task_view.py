"""World views of the SPEAR gridworld scenarios: navigation's coloured grid, fire rescue's floors.

:func:`render_grid` is a pure function from a base map (a glyph and style per cell) plus the agent,
its plan, its trail and the cells the coach last named to a Rich :class:`~rich.text.Text` no larger
than the size given: a title, optional labels above the map (the floors' names), the map (a viewport
centred on the agent when it doesn't fit; two characters per cell when there is room, four by two
rows when the whole map fits so, see :mod:`coachbot.tui.zoom`), and a legend
wrapped to the width. The words come from the scenario's dialogue file (``view_*`` keys).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

from rich.color import Color, ColorParseError
from rich.console import RenderableType
from rich.text import Text

from coachbot.tui.drawing import AGENT, AGENT_HURT, FIRE, MIN_MAP_ROWS, PLAN, TITLE_STYLE, TRAIL, map_rows, stack, window
from coachbot.tui.world import WorldView
from coachbot.tui.zoom import ZOOMED, cell_size, natural_width

Cell = tuple[int, int]
Glyph = tuple[str, str]

GOAL = ("G", "bold bright_green")
NAMED_BAD = ("x", "bold bright_white")
NAMED_GOOD = ("+", "bold bright_white")
NAMED_BG = {-1: "on dark_red", 1: "on dark_green"}
STAIRS = ("=", "grey70")
VICTIMS_BG = "on dark_green"
BELIEVED = ("?", "bold yellow")
#: Colour words that are not Rich colour names.
COLOUR_ALIASES = {"orange": "dark_orange", "silver": "grey70", "brown": "orange4", "pink": "pink1", "grey": "grey50",
                  "gray": "grey50", "violet": "purple", "teal": "dark_cyan"}


def colour_style(name: str) -> str:
    """A Rich background style for a colour word ("red" -> "on red"); unknown words get a neutral grey."""
    word = COLOUR_ALIASES.get(name.lower(), name.lower().replace(" ", "_"))
    try:
        Color.parse(word)
    except ColorParseError:
        word = "grey37"
    return f"on {word}"


def word(session, key: str, **fields) -> str:
    """A fixed line of the session's dialogue files (first variant)."""
    return session.templates.fixed(key, **fields)


def fit_label(label: str, room: int) -> str:
    """``label`` in at most ``room`` columns, shortened by whole words, never cut mid-word:
    "third floor" -> "third" -> "" (nothing rather than "third floo").

    Example:
        >>> fit_label("third floor", 20), fit_label("third floor", 9), fit_label("third floor", 3)
        ('third floor', 'third', '')
    """
    words = label.split()
    while words and len(" ".join(words)) > room:
        words.pop()
    return " ".join(words)


def wrap_legend(items: Sequence[tuple[str, str, str]], max_width: int) -> list[Text]:
    """Legend items (glyph, style, label) wrapped into lines of at most ``max_width`` cells."""
    lines: list[Text] = []
    current = Text()
    for glyph, style, label in items:
        item = Text.assemble((glyph, style), " ", label)
        if item.cell_len > max_width:
            item.truncate(max_width)
        if current.cell_len and current.cell_len + 2 + item.cell_len > max_width:
            lines.append(current)
            current = Text()
        if current.cell_len:
            current.append("  ")
        current.append_text(item)
    if current.cell_len:
        lines.append(current)
    return lines


def drawn_items(legend: Sequence[tuple[str, str, str]], drawn: set[tuple[str, str]]) -> list[tuple[str, str, str]]:
    """The legend items that stand for something drawn: a glyph drawn with (at least) the item's
    style, or for a blank item (a colour) any cell whose style has the item's.

    Example:
        >>> drawn_items([("@", "bold", "agent"), (" ", "on red", "red"), (" ", "on blue", "blue")],
        ...             {("@", "bold"), ("·", "bold cyan on red")})
        [('@', 'bold', 'agent'), (' ', 'on red', 'red')]
    """
    def shown(glyph: str, style: str) -> bool:
        want = set(style.split())
        return any((glyph == " " or ch == glyph) and want <= set(st.split()) for ch, st in drawn)

    return [item for item in legend if shown(item[0], item[1])]


def render_grid(height: int, width: int, base: Callable[[Cell], Glyph | None], *, position: Cell,
                trail: Sequence[Cell], plan: Sequence[Cell], named: frozenset[Cell], named_sign: int, hurt: bool,
                title: str, legend: Sequence[tuple[str, str, str]], max_width: int, max_height: int,
                labels: Sequence[tuple[int, str]] = ()) -> Text:
    """Draw a grid task in at most ``max_width`` x ``max_height`` cells.

    ``base(cell)`` gives a cell's glyph and style, or None for a wall. Overlays, strongest first: the
    agent, the cells the coach named (``x`` for bad, ``+`` for good, on a red or green background),
    the plan, the trail. When space is short the title goes first, then the labels, then the legend.
    The legend lists only what is drawn in the part of the map shown (:func:`drawn_items`).
    """
    if max_width < 1 or max_height < 1:
        return Text("")
    legend_rows = wrap_legend(legend, max_width)
    extra = [bool(title), bool(labels)]
    cell_width, cell_height = cell_size(width, height, max_width, max_height, lambda _: sum(extra) + len(legend_rows))
    cols = min(width, max_width // cell_width)
    want = min(height, MIN_MAP_ROWS)
    while min(height, max_height - sum(extra) - len(legend_rows)) < want and (any(extra) or legend_rows):
        if extra[0]:
            extra[0] = False
        elif extra[1]:
            extra[1] = False
        else:
            legend_rows = []
    rows = max(1, min(height, (max_height - sum(extra) - len(legend_rows)) // cell_height))
    r0, c0 = window(height, rows, position[0]), window(width, cols, position[1])
    plan_set, trail_set = frozenset(plan), frozenset(trail)
    drawn: set[tuple[str, str]] = {AGENT}  # the agent is always in view (hurt, it is drawn in red)
    lines: list[Text] = []
    if extra[0]:
        lines.append(Text(title[:max_width], style=TITLE_STYLE))
    if extra[1]:
        row = Text()
        shown = [((col - c0) * cell_width, label) for col, label in labels if 0 <= (col - c0) * cell_width < max_width]
        for i, (x, label) in enumerate(shown):
            if x < row.cell_len:
                continue
            end = shown[i + 1][0] - 1 if i + 1 < len(shown) else max_width  # up to the next label, one space apart
            fitted = fit_label(label, end - x)
            if fitted:
                row.append(" " * (x - row.cell_len))
                row.append(fitted, style="bold")
        lines.append(row)

    def overlaid(cell: Cell) -> Glyph | None:
        glyph = base(cell)
        if glyph is None:
            return None
        ch, style = glyph
        if cell == position:
            ch, style = AGENT_HURT if hurt else AGENT
        elif cell in named:
            ch, style = NAMED_BAD if named_sign < 0 else NAMED_GOOD
            style = f"{style} {NAMED_BG.get(named_sign, '')}".strip()
        elif cell in plan_set and ch == " ":
            ch, style = PLAN[0], f"{PLAN[1]} {style}".strip()
        elif cell in trail_set and ch == " ":
            ch, style = TRAIL[0], f"{TRAIL[1]} {style}".strip()
        drawn.add((ch, style))
        return ch, style

    lines.extend(map_rows(r0, rows, c0, cols, cell_width, cell_height, overlaid))
    if legend_rows:  # the space was laid out for the whole legend; what is drawn takes no more
        legend_rows = wrap_legend(drawn_items(legend, drawn), max_width)
    lines.extend(legend_rows)
    return stack(lines)


def render_navigation(view, session, *, max_width: int, max_height: int) -> Text:
    """The coloured grid: colours as backgrounds, G goals, the agent and what the coach named."""
    d = view.domain
    colours = {c.key: colour_style(c.name) for c in d.colours}

    def base(cell: Cell) -> Glyph | None:
        ch = d.terrain[cell[0]][cell[1]]
        if ch == "#":
            return None
        if ch == "G":
            return GOAL
        return (" ", colours.get(ch, ""))

    legend = [(AGENT[0], AGENT[1], word(session, "view_agent")), (GOAL[0], GOAL[1], word(session, "view_goal"))]
    on_map = {ch for row in d.terrain for ch in row}  # a domain may define colours its map does not use
    legend += [(" ", colours[c.key], c.name) for c in d.colours if c.key in on_map]
    legend += [(PLAN[0], PLAN[1], word(session, "view_plan")), (TRAIL[0], TRAIL[1], word(session, "view_trail"))]
    if view.highlight:
        mark = NAMED_BAD if view.highlight_sign < 0 else NAMED_GOOD
        legend.append((mark[0], f"{mark[1]} {NAMED_BG[view.highlight_sign]}", word(session, "view_told")))
    return render_grid(d.height, d.width, base, position=view.position, trail=view.trail, plan=view.plan,
                       named=view.highlight, named_sign=view.highlight_sign, hurt=view.outcome == "trap",
                       title=d.name, legend=legend, max_width=max_width, max_height=max_height)


def render_fire_rescue(view, session, *, max_width: int, max_height: int) -> Text:
    """The floors side by side: fires, stairs, the victims' rooms (green), where the rescuer thinks they are."""
    d = view.domain
    victims = {c for room, floor in d.victims for c in d.room_cells(room, floor)}
    fires = frozenset(d.fires)

    def base(cell: Cell) -> Glyph | None:
        ch = d.terrain[cell[0]][cell[1]]
        if ch == "#":
            return None
        if cell in fires:
            return FIRE
        if cell in view.believed_victims and cell not in victims:
            return BELIEVED
        bg = VICTIMS_BG if cell in victims else ""
        if ch == "=":
            return (STAIRS[0], f"{STAIRS[1]} {bg}".strip())
        return (" ", bg)

    # "first floor" over each floor's first column ("the " dropped: a label has little room)
    labels = [(c0, d.floors[i].removeprefix("the ")) for i, (_, _, c0, _) in enumerate(d.blocks)]
    legend = [(AGENT[0], AGENT[1], word(session, "view_agent")), (FIRE[0], FIRE[1], word(session, "view_fire")),
              (" ", VICTIMS_BG, word(session, "view_victims")),
              (BELIEVED[0], BELIEVED[1], word(session, "view_believed")),
              (STAIRS[0], STAIRS[1], word(session, "view_stairs")), (PLAN[0], PLAN[1], word(session, "view_plan"))]
    if view.highlight:
        mark = NAMED_BAD if view.highlight_sign < 0 else NAMED_GOOD
        legend.append((mark[0], f"{mark[1]} {NAMED_BG[view.highlight_sign]}", word(session, "view_told")))
    return render_grid(d.height, d.width, base, position=view.position, trail=view.trail, plan=view.plan,
                       named=view.highlight, named_sign=view.highlight_sign, hurt=view.outcome == "fire",
                       title=d.name, legend=legend, max_width=max_width, max_height=max_height, labels=labels)


class _GridTaskWorldView(WorldView):
    render_fn: Callable = staticmethod(render_navigation)

    def render_world(self, width: int, height: int) -> RenderableType:
        return type(self).render_fn(self.snapshot, self.session, max_width=width, max_height=height)

    def get_content_width(self, container, viewport) -> int:
        """Four, two or one column per cell, whatever fits in half the screen (:mod:`coachbot.tui.zoom`)."""
        d = self.session.domain

        def other_rows(width: int) -> int:  # title, labels and legend, as drawn at that width
            if self.snapshot is None:
                return container.height  # not started yet: no zoom until the first snapshot
            drawn = type(self).render_fn(self.snapshot, self.session, max_width=width, max_height=container.height * 4)
            return drawn.plain.count("\n") + 1 - ZOOMED[1] * d.height + 1  # + 1: room for the legend to grow

        return max(natural_width(d.width, d.height, viewport.width, container.height, other_rows), 16)


class NavigationWorldView(_GridTaskWorldView):
    """The navigation grid widget."""

    render_fn = staticmethod(render_navigation)


class FireRescueWorldView(_GridTaskWorldView):
    """The fire-rescue building widget."""

    render_fn = staticmethod(render_fire_rescue)
