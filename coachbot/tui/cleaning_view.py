"""The cleaning world view: the objects on the table, the robot's hand, the trash can.

:func:`render_cleaning` is a pure function from a :class:`~coachbot.scenarios.reward_tasks.cleaning.CleaningView`
to a Rich :class:`~rich.text.Text` within the size given. A long table shows a window of objects
around the robot.
"""

from __future__ import annotations

from rich.console import RenderableType
from rich.text import Text

from coachbot.tui.drawing import TITLE_STYLE, stack
from coachbot.tui.grid_task_view import word, wrap_legend
from coachbot.tui.world import WorldView

HAND = ("▶", "bold bright_yellow")
IN_TRASH = ("✓", "green")
LEFT = ("·", "cyan")
NOT_TRASH = ("!", "bold bright_red")
NAMED_BG = "on dark_red"


def render_cleaning(view, session, *, max_width: int, max_height: int) -> Text:
    """Draw the table in at most ``max_width`` x ``max_height`` cells.

    Rows: the table's name, one line per object (``▶`` the robot's hand, ``✓`` in the trash, ``·``
    left; ``!`` what the coach knows is not trash; the last update's objects on red), the trash can,
    a legend. When space is short the legend goes first, then the title, then the trash can.
    """
    if max_width < 1 or max_height < 1:
        return Text("")
    d = view.domain
    name_width = max(len(o.phrase) for o in d.objects)
    keys = {"table": "view_on_table", "trash": "view_in_trash", "left": "view_left", "reaching": "view_reaching"}
    words = {k: word(session, v) for k, v in keys.items()}
    if 4 + name_width + max(len(w) for w in words.values()) > max_width:  # the short words, never a cut one
        words = {k: word(session, v + "_short") for k, v in keys.items()}
    status_words = {k: v for k, v in words.items() if k != "reaching"}
    rows: list[Text] = []
    for i, obj in enumerate(d.objects):
        status = view.status[i]
        mark = HAND if i == view.current else IN_TRASH if status == "trash" else LEFT if status == "left" else (" ", "")
        line = Text.assemble((mark[0], mark[1]), (NOT_TRASH[0] if not obj.trash else " ", NOT_TRASH[1]), " ")
        line.append(obj.phrase.ljust(name_width), "bold" if i == view.current else "")
        line.append("  ")
        said = words["reaching"] if i == view.current and view.phase == 0 else status_words[status]
        line.append(said, "dim" if status == "table" and i != view.current else "")
        if i in view.named:
            line.stylize(NAMED_BG)
        line.truncate(max_width)
        rows.append(line)
    inside = [o.phrase for o, s in zip(d.objects, view.status) if s == "trash"]
    trash = Text(word(session, "view_trash_can", items=", ".join(inside) or word(session, "view_empty")))
    trash.truncate(max_width, overflow="ellipsis")
    legend = wrap_legend([(HAND[0], HAND[1], word(session, "view_hand")),
                          (NOT_TRASH[0], NOT_TRASH[1], word(session, "view_not_trash")),
                          (" ", NAMED_BG, word(session, "view_told"))], max_width)
    extras = {"title": [Text(d.name[:max_width], style=TITLE_STYLE)], "trash": [trash], "legend": legend}
    for drop in ("legend", "title", "trash"):
        if sum(len(v) for v in extras.values()) + min(len(rows), 3) <= max_height:
            break
        extras[drop] = []
    room = max(1, max_height - sum(len(v) for v in extras.values()))
    centre = view.current if view.current is not None else len(rows) - 1
    first = max(0, min(centre - room // 2, len(rows) - room))
    lines = extras["title"] + rows[first:first + room] + extras["trash"] + extras["legend"]
    return stack(lines[:max_height])


class CleaningWorldView(WorldView):
    """The tabletop widget: redraws from the ``view()`` snapshot after every turn."""

    def render_world(self, width: int, height: int) -> RenderableType:
        return render_cleaning(self.snapshot, self.session, max_width=width, max_height=height)

    def get_content_width(self, container, viewport) -> int:
        d = self.session.domain
        natural = 4 + max(len(o.phrase) for o in d.objects) + 40
        return max(16, min(natural, viewport.width // 2))
