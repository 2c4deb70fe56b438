"""World views of the RARE scenarios: the colour-Sudoku board and the two-rewards grid, each with
a belief panel showing the posterior over comprehension hypotheses, updated after every move
(hidden from the participant in the ``none`` and ``control`` conditions, as is the grid's warned route).

The render functions are pure (a session's ``view()`` snapshot in, a Rich ``Text`` no larger than
the space out), so tests can check them without an app. The widgets warm up pomegranate in a
background worker on mount: the first screen appears at once, and by the time the first move
needs the RARE-HMM the few seconds of importing it have passed.
"""

from __future__ import annotations

import textwrap
from functools import lru_cache

from rich.console import RenderableType
from rich.text import Text
from textual.binding import Binding

from coachbot.dialogue.templates import Templates, load_templates
from coachbot.scenarios.rare_games.words import phrase
from coachbot.session.turns import UserTurn
from coachbot.tui.drawing import stack
from coachbot.tui.world import WorldView

#: Background styles for colour names; colours not listed get the palette by index.
COLOUR_STYLES = {"red": "on red3", "orange": "on dark_orange", "yellow": "on yellow3", "green": "on green4",
                 "blue": "on blue3", "purple": "on purple4"}
PALETTE = ("on red3", "on dark_orange", "on yellow3", "on green4", "on blue3", "on purple4")
BAR = "█"


@lru_cache(maxsize=1)
def _words() -> Templates:
    return load_templates("rare", "sudoku")


def _w(key: str, **fields) -> str:
    return phrase(_words(), key, **fields)


def _style(colours: tuple[str, ...], c: int) -> str:
    return COLOUR_STYLES.get(colours[c].lower(), PALETTE[c % len(PALETTE)])


def _wrapped(text: str, width: int, style: str = "") -> list[Text]:
    """``text`` wrapped to ``width`` columns (an 80-column terminal gives the view about 37): labels
    and legends are read in full rather than cut mid-word. A legend's items (two spaces apart)
    stay whole on one line when they fit ("$ reward", not "$" and "reward" on two lines).

    Example:
        >>> [t.plain for t in _wrapped("@ agent  $ reward  ? imagined", 18)]
        ['@ agent  $ reward', '? imagined']
    """
    width = max(1, width)
    lines: list[str] = []
    for item in text.split("  "):
        item = item.strip()
        if lines and len(lines[-1]) + 2 + len(item) <= width:
            lines[-1] += "  " + item
        elif len(item) <= width:
            lines.append(item)
        else:
            lines.extend(textwrap.wrap(item, width))
    return [Text(part, style=style) for part in lines if part] or [Text("")]


def _fit(text: str, width: int) -> str:
    """``text`` in at most ``width`` columns, with an ellipsis when it had to be cut."""
    return text if len(text) <= width else text[:max(0, width - 1)] + "…"


def factor_word(factor: str, names: dict[str, str] | None = None) -> str:
    """A factor as the belief panel names it: ``names`` (the two-rewards' "+10"), else its
    ``tui_factor_<id>`` word ("row rule"), else its id."""
    if names and factor in names:
        return names[factor]
    key = f"tui_factor_{factor}"
    return _w(key) if _words().has(key) else factor


def compact_label(hyp: dict, names: dict[str, str] | None = None) -> str:
    """``misses row rule, finish rule, imagines column rule``; ``knows all`` for the expert's comprehension."""
    parts = []
    if hyp.get("lacks"):
        parts.append(_w("tui_lacks", factors=", ".join(factor_word(f, names) for f in hyp["lacks"])))
    if hyp.get("imagines"):
        parts.append(_w("tui_imagines", factors=", ".join(factor_word(f, names) for f in hyp["imagines"])))
    return ", ".join(parts) or _w("tui_knows_all")


def belief_lines(belief: dict, width: int, rows: int, names: dict[str, str] | None = None) -> list[Text]:
    """The belief panel: a title, the top hypotheses with bars, then P(knows) per factor."""
    if rows <= 0 or width <= 0:
        return []
    out = [Text(_fit(_w("tui_belief", moves=belief["moves"], observation=belief["observation"]), width), style="bold")]
    labels = [compact_label(hyp, names) for hyp in belief["hypotheses"][:max(0, rows - 2)]]
    # The labels as long as they need (up to all but a 4-cell bar), the bars get the rest.
    label_w = max(1, min(width - 10, max((len(x) for x in labels), default=1)))
    bar_w = max(4, min(12, width - label_w - 6))
    for hyp in belief["hypotheses"][:max(0, rows - 2)]:
        filled = int(round(hyp["p"] * bar_w))
        line = Text(_fit(compact_label(hyp, names), label_w).ljust(label_w) + " ")
        line.append(BAR * filled, "cyan")
        line.append(" " * (bar_w - filled))
        line.append(f" {hyp['p']:.2f}"[: max(0, width - line.cell_len)])
        line.truncate(width)
        out.append(line)
    if len(out) < rows and belief["marginals"]:
        knows = _w("tui_knows") + " " + " ".join(f"{factor_word(k, names).replace(' ', chr(160))}\u00a0{v:.0%}"
                                                 for k, v in belief["marginals"].items())
        out.extend(Text(t.plain.replace("\u00a0", " "), style="dim") for t in _wrapped(knows, width))
    return out[:rows]


#: Conditions whose participant must not see what the coach believes (the study's baselines): the
#: panel says it is hidden; the log and the experimenter's F2 inspector keep the numbers.
HIDDEN_BELIEF = ("none", "control")


def belief_panel(belief: dict, condition: str | None, width: int, rows: int,
                 names: dict[str, str] | None = None) -> list[Text]:
    """:func:`belief_lines`, or one line saying the belief is hidden in a control condition."""
    if condition in HIDDEN_BELIEF:
        return _wrapped(_w("tui_belief_hidden", condition=condition), width, "dim")[:rows]
    return belief_lines(belief, width, rows, names)


def render_sudoku(view, *, max_width: int, max_height: int) -> Text:
    """Draw a :class:`~coachbot.scenarios.rare_games.sudoku.SudokuView`: board, staged block, robot's blocks, belief."""
    if max_width < 1 or max_height < 1:
        return Text("")
    lines: list[Text] = []
    mode = _w("tui_mode_watch" if view.mode == "watch" else "tui_mode_play")
    head = f"{view.name} · {_w('tui_beat', beat=view.beat, condition=view.condition)} · {mode}"
    if view.outcome:
        head += " · " + _w("tui_over", outcome=view.outcome)
    lines.extend(_wrapped(head, max_width, "bold"))
    lines.append(Text("   " + "".join(f" {c + 1} " for c in range(6))))
    for r in range(6):
        row = Text(f"{r + 1}  ")
        for c in range(6):
            i = r * 6 + c
            v = view.board[i]
            if v >= 0:
                style = _style(view.colours, v)
                if i in view.fixed:
                    style += " bold"
                elif i in view.robot_cells:
                    style += " dim"
                row.append(f" {view.letters[v]} ", style)
            elif i == view.human_cell:
                if view.staged is not None:
                    row.append(f"▸{view.letters[view.staged]}◂", _style(view.colours, view.staged)
                               + (" blink" if view.warned else ""))
                else:
                    row.append(" ▸ ", "bold")
            elif i == view.robot_cell:
                row.append(" · ", "dim")
            else:
                row.append(" . ", "grey50")
        if r == 0:
            row.append(" " + _w("tui_robot"), "dim")
        if r == 5:
            row.append(" " + _w("tui_you"), "dim")
        lines.append(row)
    if view.human_cell is None:
        lines.append(Text(_w("tui_rows_done")))
    elif view.staged is None:
        lines.append(Text(_w("tui_nothing_staged")))
    else:
        cell = _w("cell", row=view.human_cell // 6 + 1, col=view.human_cell % 6 + 1)
        key = "tui_staged_warned" if view.warned else "tui_staged"
        lines.extend(_wrapped(_w(key, colour=view.colours[view.staged], cell=cell), max_width,
                              "bold red" if view.warned else ""))
    for key, fields in (("tui_board_legend", {}), ("tui_keys", {"colours": "".join(view.letters)})):
        lines.extend(_wrapped(_w(key, **fields), max_width, "dim"))
    room = max_height - len(lines) - 1
    if room > 1:
        lines.append(Text(""))
        lines.extend(belief_panel(view.belief, view.condition, max_width, room))
    return stack(lines[:max_height], max_width)


def render_grid(view: dict, *, max_width: int, max_height: int) -> Text:
    """Draw the two-rewards grid: the agent, its trail, the rewards, the warned route, and the belief."""
    if max_width < 1 or max_height < 1:
        return Text("")
    passable = view["passable"]
    h, w = passable.shape
    factors = {f.cell: f for f in view["factors"]}
    # the warned route shows where the warning is about: an explanation the control conditions do not give
    trail = set(view["trail"])
    route = set(view["route"]) if view.get("condition") not in HIDDEN_BELIEF else set()
    steps = _w("tui_steps", steps=view["steps"], score=format(view["score"], "g"))
    lines = _wrapped(f"{view['name']} · {steps}", max_width, "bold")  # wrapped, never cut (80x24)
    labels = [f"{f.reward:+g}" if not f.factor.imagined else "?" for f in view["factors"]]
    cw = max(3, max((len(x) for x in labels), default=1) + 1)
    cw = cw if w * cw <= max_width else 1
    for r in range(h):
        row = Text()
        for c in range(w):
            cell = (r, c)
            if not passable[r, c]:
                row.append("█" * cw, "grey50")
                continue
            f = factors.get(cell)
            if cell == view["position"]:
                glyph, style = "@", "bold bright_yellow"
            elif f is not None:
                label = f"{f.reward:+g}" if cw > 1 else "$"
                glyph, style = (label if not f.factor.imagined else "?"), ("dim magenta" if f.factor.imagined else "bold green")
            elif cell in route:
                glyph, style = "·", "bold red"
            elif cell in trail:
                glyph, style = "o", "yellow"
            else:
                glyph, style = ".", "grey37"  # open floor: without a mark the grid has no visible edge
            row.append(glyph[:cw].center(cw), style)
        lines.append(row)
    lines.extend(_wrapped(_w("tui_grid_legend"), max_width, "dim"))
    room = max_height - len(lines) - 1
    if room > 1:
        lines.append(Text(""))
        names = {f.factor.id: f"{f.reward:+g}" for f in view["factors"]}  # "+10", not its id "r1"
        lines.extend(belief_panel(view["belief"], view.get("condition"), max_width, room, names))
    return stack(lines[:max_height], max_width)


class _RareView(WorldView):
    def on_mount(self) -> None:
        from coachbot.mind.hmm import warm_up

        from coachbot.tui.turn_queue import in_background

        def warm() -> None:  # after the first screen is drawn, so it never delays it
            in_background(warm_up, "rare-warm-up")

        if getattr(getattr(self.session, "mind", None), "filter", None) is not None \
                and self.session.mind.filter.backend == "pomegranate":
            self.call_after_refresh(warm)

    def get_content_width(self, container, viewport) -> int:
        return max(30, min(60, viewport.width // 2))


class SudokuWorldView(_RareView):
    """The colour-Sudoku board with the belief panel; 1-6 stage a colour, p places, r returns."""

    BINDINGS = [
        *(Binding(str(k + 1), f"stage({k})", show=False) for k in range(6)),
        Binding("p", "move('place')", "Place"),
        Binding("r", "move('return')", "Return"),
    ]

    def render_world(self, width: int, height: int) -> RenderableType:
        return render_sudoku(self.snapshot, max_width=width, max_height=height)

    def action_stage(self, colour: int) -> None:
        self.app.play_turn(UserTurn.say(f"stage {self.session.domain.colours[colour]}"))

    def action_move(self, what: str) -> None:
        self.app.play_turn(UserTurn.say(what))


class TwoRewardsWorldView(_RareView):
    """The two-rewards grid with the belief panel; arrow keys move the agent."""

    BINDINGS = [
        Binding("up", "go('up')", show=False), Binding("down", "go('down')", show=False),
        Binding("left", "go('left')", show=False), Binding("right", "go('right')", show=False),
    ]

    def render_world(self, width: int, height: int) -> RenderableType:
        return render_grid(self.snapshot, max_width=width, max_height=height)

    def action_go(self, direction: str) -> None:
        self.app.play_turn(UserTurn.say(direction))
