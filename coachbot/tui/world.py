"""World views: the left pane of the TUI, one per scenario, looked up by ``session.scenario``.

A world view is a focusable widget that draws the session's world and carries the map-mode key
bindings (play, step, speed, talk, quit); it has focus by default. The app calls
:meth:`WorldView.refresh_view` after every turn with the session's ``view()`` snapshot, taken on
the thread that played the turn: a world view draws from :attr:`WorldView.snapshot` and never calls
``session.view()`` itself, since the next turn may be being played on that thread meanwhile (it
may read the session's fixed parts: its domain, building or templates). Scenarios register theirs in :data:`WORLD_VIEWS`
as ``module:Class`` strings (imported only when used), like :mod:`coachbot.registry` does; a
scenario without one gets :class:`PlaceholderView`.
"""

from __future__ import annotations

import importlib
from typing import Any

from rich.console import RenderableType
from rich.text import Text
from textual import events
from textual.binding import Binding
from textual.widget import Widget

from coachbot.registry import SCENARIOS
from coachbot.tui.lines import line

#: Scenario id -> ``module:Class`` (or the class itself) of its world view: the registry's
#: ``world_view`` entries, plus any :func:`register_world_view` adds.
WORLD_VIEWS: dict[str, str | type["WorldView"]] = {s.id: s.world_view for s in SCENARIOS.values() if s.world_view}


def register_world_view(scenario: str, view: str | type["WorldView"]) -> None:
    """Make ``view`` (a class or a ``module:Class`` string) the world view of ``scenario``."""
    WORLD_VIEWS[scenario] = view


def world_view_class(scenario: str) -> type["WorldView"]:
    """The world view class for ``scenario``; :class:`PlaceholderView` when none is registered."""
    entry = WORLD_VIEWS.get(scenario)
    if entry is None:
        return PlaceholderView
    if isinstance(entry, str):
        module, _, name = entry.partition(":")
        entry = getattr(importlib.import_module(module), name)
    return entry


def world_view_for(session: Any, **kwargs: Any) -> "WorldView":
    """A new world view widget for ``session`` (keyword arguments go to the widget)."""
    return world_view_class(getattr(session, "scenario", ""))(session, **kwargs)


class WorldView(Widget, can_focus=True):
    """Base class of world views: the session, the map-mode bindings and a redraw hook.

    Subclasses override :meth:`render_world`, drawing :attr:`snapshot` (and may override
    ``get_content_width``).
    """

    BINDINGS = [
        # ids: the actions keys.toml ($XDG_CONFIG_HOME/coachbot/) may remap (coachbot.tui.keys).
        Binding("space", "app.toggle_play", line("key_play"), id="play"),
        Binding("n", "app.step_once", line("key_step"), id="step"),
        Binding("plus", "app.faster", line("key_faster"), key_display="+", id="faster"),
        Binding("equals_sign", "app.faster", line("key_faster"), show=False),
        Binding("minus", "app.slower", line("key_slower"), key_display="-", id="slower"),
        Binding("slash", "app.talk", line("key_talk"), key_display="/", id="talk"),
        Binding("i,enter", "app.talk", line("key_talk"), show=False),
        # Not shown in the footer: a printable quit key starts a typed line (see map_key), ctrl+q is shown.
        Binding("q", "app.quit", line("key_quit"), id="quit_map", show=False),
    ]

    def __init__(self, session: Any, **kwargs: Any):
        super().__init__(**kwargs)
        self.session = session
        self.ready = False  # set by the first refresh_view(), once the session has started
        #: The session's ``view()`` after the last turn shown (None before the first).
        self.snapshot: Any = None

    def map_key(self, key: str) -> bool:
        """Whether ``key`` is one of this view's own (map) keys, as remapped by the keymap.

        Not the map's quit key when it is a printable one (``q``): a line such as "quick question"
        typed on the map starts with it, so it starts a line like any other letter; the line "q"
        still quits (the parser's ``quit``), and so does ctrl+q anywhere.
        """
        try:
            active = self.screen.active_bindings.get(key)
        except Exception:  # noqa: BLE001  (no screen yet)
            return False
        return active is not None and active.node is self and active.binding.action != "app.quit"

    async def _on_key(self, event: events.Key) -> None:
        # A typed line is never taken as map keys. A printable key that is not a map key starts a
        # line in the chat input; once a line is started (or the input holds text) every key goes
        # there, bound or not, until the person leaves the input with Escape. Keys are re-posted to
        # the input in the order they arrived, so nothing is lost while its focus is being moved.
        app = self.app
        typing = getattr(app, "typing", None)
        if typing is not None and typing(event, self):
            event.stop()
            event.prevent_default()
            return
        await super()._on_key(event)

    def refresh_view(self, snapshot: Any) -> None:
        """Redraw from ``snapshot``, the session's view after a turn (called by the app after every turn)."""
        first = not self.ready
        self.ready = True
        self.snapshot = snapshot
        self.refresh(layout=first)  # the first snapshot may change the width the view asks for

    def render(self) -> RenderableType:
        if not self.ready:
            return Text("")
        return self.render_world(self.size.width, self.size.height)

    def render_world(self, width: int, height: int) -> RenderableType:
        """Draw the world within ``width`` x ``height`` cells."""
        raise NotImplementedError


class PlaceholderView(WorldView):
    """The world view of a scenario that has none: one line saying so."""

    def render_world(self, width: int, height: int) -> RenderableType:
        return Text(line("no_world_view", scenario=getattr(self.session, "scenario", "?")), style="dim italic")

    def get_content_width(self, container, viewport) -> int:
        return max(12, min(30, container.width // 3))


class LoadingView(WorldView):
    """The left pane while the session is being made: "getting ready…" (replaced once it has started)."""

    def __init__(self, **kwargs: Any):
        super().__init__(None, **kwargs)

    def render(self) -> RenderableType:
        return Text(line("state_getting_ready"), style="dim italic")

    def render_world(self, width: int, height: int) -> RenderableType:
        return self.render()

    def get_content_width(self, container, viewport) -> int:
        return max(16, min(36, container.width // 3))
