"""The terminal UI: a thin Textual shell around :class:`~coachbot.session.runner.SessionRunner`.

The app has no session logic: every key that moves the world or talks to the coach becomes a
:class:`~coachbot.session.turns.UserTurn` put on a :class:`~coachbot.tui.turn_queue.TurnQueue`,
whose one worker thread plays the turns in order and posts each result back; its events are shown
in the chat (through :func:`~coachbot.session.printer.event_line`) and the world view redraws from
the snapshot taken with them. The UI thread never waits for a turn: while one is played the status
bar says "thinking…", and scrolling, F1, F2 and typing (more turns queue behind it) keep working.
The runner flushes the log after every turn; quitting closes it, and :func:`run_app` closes it in
a ``finally`` whatever happens.

Layout: world view (left) | chat (right; the inspector, when toggled, under it), then the input line,
the status bar and the footer. F1 opens the help, F2 the inspector, F3 switches light/dark, ctrl+p
opens the command palette; keys can be remapped (:mod:`coachbot.tui.keys`).
"""

from __future__ import annotations

import asyncio
from collections.abc import Iterable
from pathlib import Path
from typing import TYPE_CHECKING, Any

from rich.text import Text
from textual import events
from textual.app import App, ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.message import Message
from textual.timer import Timer
from textual.widget import Widget
from textual.widgets import Footer, Input, RichLog

from coachbot.session.events import Event
from coachbot.session.printer import event_line
from coachbot.session.turns import UserTurn
from coachbot.tui.inspector import Inspector
from coachbot.tui.lines import line
from coachbot.tui.turn_queue import (OpenFailed, SessionOpened, TurnFailed, TurnPlayed, TurnQueue, asked_to_quit,
                                     in_background, session_view)
from coachbot.tui.app_parts import (APP_KEYS, DEFAULT_SPEED, NOTE_STYLE, PALETTE_KEY, QUIT_GRACE, SPEEDS,  # noqa: F401
                                    STATUS_SEPARATOR, THEMES, ChatActions, Panels, Playback, Quitting, StatusLine)
from coachbot.tui.world import LoadingView, WorldView, world_view_for

if TYPE_CHECKING:  # the log writer brings numpy and mcap: imported once a session is there
    from coachbot.session.runner import SessionRunner



class ChatLog(RichLog, can_focus=False):
    """The conversation, wrapped to the pane's width and re-wrapped when it changes.

    Not focusable, so keys stay with the world view or the input.
    """

    def __init__(self, **kwargs: Any):
        super().__init__(**kwargs)
        #: Every line written, kept to re-wrap them when the pane is resized.
        self.entries: list[Text] = []
        self._wrapped_at = 0

    def add(self, text: Text) -> None:
        """Write ``text`` at the end, wrapped to the pane's current width."""
        self.entries.append(text)
        self.write(text, width=self._width())

    def _width(self) -> int | None:
        # RichLog would otherwise wrap at the console's width when that is smaller (as in tests).
        if not self._size_known:
            return None  # RichLog defers the write until it is; on_resize then re-wraps
        return self.scrollable_content_region.width or None

    def on_resize(self, event: events.Resize) -> None:
        super().on_resize(event)  # writes what was deferred until the size was known
        width = self._width()
        if width is not None and width != self._wrapped_at:
            self._wrapped_at = width
            self.clear()
            for text in self.entries:
                self.write(text, width=width)


class ChatInput(Input):
    """The line for talking to the coach; Escape gives focus back to the world view."""

    BINDINGS = [Binding("escape", "app.focus_world", line("key_back"))]

    async def _on_key(self, event: events.Key) -> None:
        # Enter is handled here, in the order the keys arrived, not as a binding: a binding runs
        # only once the key has bubbled up to the app, and by then the input may already hold the
        # next line's keys (typed during a slow turn), which would be sent merged with this one.
        if event.key == "enter":
            event.stop()
            event.prevent_default()
            await self.action_submit()
            return
        await super()._on_key(event)

    async def action_submit(self) -> None:
        """Send the line and clear it at once, before the app runs the turn.

        Clearing here (not in the app's handler) keeps lines separate: keys typed while a slow
        turn runs queue up behind it and start a new line, instead of being wiped when the app
        clears the input after the turn.
        """
        value = self.value
        self.value = ""
        self.post_message(self.Submitted(self, value, None))


class StatusBar(Widget):
    """One line: step, score, playing/paused, speed, log file; cut with an ellipsis if too long."""

    def __init__(self, **kwargs: Any):
        super().__init__(**kwargs)
        self.parts: list[str] = []

    def set_parts(self, parts: list[str]) -> None:
        self.parts = parts
        self.refresh()

    @property
    def text(self) -> Text:
        return Text(STATUS_SEPARATOR.join(self.parts))

    def render(self) -> Text:
        width = max(self.size.width, 1)
        text = self.text
        if text.cell_len > width and self.parts:  # the log's name goes short first ("log coachbot…seed0.mcap")
            last = self.parts[-1]
            room = width - (text.cell_len - len(last))
            if last.startswith(line("status_log", log="")) and room >= 12:
                keep = room - 1
                head, tail = keep // 2, keep - keep // 2
                text = Text(STATUS_SEPARATOR.join([*self.parts[:-1], last[:head] + "…" + last[-tail:]]))
        text.truncate(width, overflow="ellipsis")
        text.no_wrap = True
        return text


class WarmedUp(Message):
    """Posted by the warm-up thread when the slow imports and caches are loaded (or failed to)."""


class CoachApp(StatusLine, Playback, ChatActions, Panels, Quitting, App[Path | None]):
    """The coaching TUI for one session; the app's result is the log path.

    Args:
        session: A not yet started session, or a function making one: then the screen paints at
            once with a "getting ready…" line while the session is made (WordNet, a planner) on
            the turn worker thread, and typed lines queue behind it.
        log_path: Where the runner writes the MCAP log.
    """

    CSS_PATH = "app.tcss"
    TITLE = "coachbot"
    # The palette is on (ctrl+p) but kept out of the footer, which would cut "^q Quit" at 80 columns.
    COMMAND_PALETTE_BINDING = PALETTE_KEY
    BINDINGS = [
        Binding(APP_KEYS["quit"], "quit", line("key_quit"), priority=True, id="quit"),
        Binding(APP_KEYS["help"], "help", line("key_help"), show=False, id="help"),
        Binding(APP_KEYS["inspector"], "toggle_inspector", line("key_inspector"), show=False, id="inspector"),
        Binding(APP_KEYS["theme"], "toggle_theme", line("key_theme"), show=False, id="theme"),
    ]

    def __init__(self, session: Any, log_path: str | Path | None, keymap: dict[str, str] | None = None,
                 **kwargs: Any):
        super().__init__(**kwargs)
        self.session = session
        #: Binding id -> keys, from :func:`coachbot.tui.keys.load_keys` (empty: the defaults).
        self.keymap = dict(keymap or {})
        self.set_keymap(self.keymap)
        self.log_path = Path(log_path) if log_path is not None else None
        self._make_session = session if callable(session) and not hasattr(session, "step") else None
        if self._make_session is None:
            from coachbot.session.runner import SessionRunner  # noqa: PLC0415

            self.runner: SessionRunner | None = SessionRunner(session, log_path)
        else:
            self.session, self.runner = None, None
        #: Plays the turns on one worker thread, which owns the session from the first turn on.
        self.turns = TurnQueue(self.runner, self)
        #: Whether the session has been made and started (at once when a session was given).
        self.ready = False
        #: Whether the warm-up thread is still loading models (see :func:`warm_up`).
        self.warming = False
        #: The events shown so far (the UI thread's copy; the runner's list grows on the worker).
        self.events: list[Event] = []
        #: Whether the episode was over after the last turn shown.
        self.finished = False
        #: When a Pilot presses keys, it waits for the turns they started (see :meth:`_press_keys`).
        self.pilot_waits_for_turns = True
        self.speed_index = SPEEDS.index(DEFAULT_SPEED)
        self.playing = False
        self._timer: Timer | None = None
        self._closed = False
        self._quitting = False
        self._pending = 0  # turns put on the queue and not shown yet
        #: Whether the person has started a line: from then on every key on the map goes to the
        #: input, until Escape (see :meth:`typing`).
        self._typing = False
        self._settled = asyncio.Event()
        self._settled.set()

    # ------------------------------------------------------------------ layout
    def compose(self) -> ComposeResult:
        with Horizontal(id="main"):
            yield world_view_for(self.session, id="world") if self.session is not None else LoadingView(id="world")
            with Vertical(id="side"):  # the inspector goes under the chat, so the chat keeps its width
                yield ChatLog(id="chat", wrap=True, min_width=1, markup=False, highlight=False)
                yield Inspector(id="inspector")
        # Not selecting on focus: keys forwarded from the map while the focus moves would replace the first ones.
        yield ChatInput(placeholder=line("input_placeholder"), id="say", select_on_focus=False)
        yield StatusBar(id="status")
        yield Footer(show_command_palette=False)

    def _part(self, selector: str, kind: type[Widget]) -> Any:
        # From the app's own screen, not the active one: a turn may be shown under F1's help or the palette.
        return self.screen_stack[0].query_one(selector, kind)

    @property
    def inspector(self) -> Inspector:
        return self._part("#inspector", Inspector)

    @property
    def world(self) -> WorldView:
        return self._part("#world", WorldView)

    @property
    def chat(self) -> ChatLog:
        return self._part("#chat", ChatLog)

    @property
    def status(self) -> StatusBar:
        return self._part("#status", StatusBar)

    @property
    def say(self) -> ChatInput:
        return self._part("#say", ChatInput)

    @property
    def speed(self) -> float:
        return SPEEDS[self.speed_index]

    def on_mount(self) -> None:
        if self._make_session is not None:
            self.note(line("getting_ready"))
            self._set_pending(self._pending + 1)
            # Made once the first frame is on screen: the session's imports (scipy, pulp, torch) on the
            # worker thread would otherwise hold the interpreter while the screen is being drawn.
            self.call_after_refresh(self.turns.open, self._make_session, self.log_path)
            self.world.focus()
            self._update_status()
            return
        # Started here, before the worker thread exists: no other thread touches the session yet.
        self._started(self.runner.start(), session_view(self.session), self.runner.finished)

    def _started(self, events: list[Event], view: object, finished: bool) -> None:
        self.ready = True
        self._show(events, view, finished)
        self.note(line("hint"))
        if not self._typing:
            self.world.focus()
        # Load what a later turn may need (WordNet for grounding names) while the user reads; a turn
        # waiting for it says so in the status bar ("loading the coach's models…").
        session = self.session
        self.warming = True

        def work() -> None:
            try:
                warm_up(session)
            finally:
                self.post_message(WarmedUp())

        in_background(work, "coachbot-warm-up")

    def on_warmed_up(self, message: WarmedUp) -> None:
        self.warming = False
        self._update_status()

    async def on_session_opened(self, message: SessionOpened) -> None:
        self.runner, self.session = message.runner, message.runner.session
        self._set_pending(self._pending - 1)
        old = self.world
        had_focus = self.focused is old
        await old.remove()
        view = world_view_for(self.session, id="world")
        await self.screen_stack[0].query_one("#main", Horizontal).mount(view, before=0)
        self._started(message.events, message.view, message.finished)
        if not had_focus and not self._typing:
            self.say.focus()
        if self._quitting and not self._pending:
            self._finish()

    def on_open_failed(self, message: OpenFailed) -> None:
        self._set_pending(0)
        self._closed = True
        error = message.error
        self.exit(None, return_code=2, message=Text(f"coachbot: error: {error}", style="bold red"))

    # ------------------------------------------------------------------ turns
    def play_turn(self, turn: UserTurn) -> None:
        """Queue ``turn`` behind the turns not played yet; its events are shown when it has been played."""
        if self._closed or self._quitting:
            return
        self._set_pending(self._pending + 1)
        self.turns.put(turn)
        self._update_status()

    def _set_pending(self, count: int) -> None:
        self._pending = count
        if count:
            self._settled.clear()
        else:
            self._settled.set()

    @property
    def thinking(self) -> bool:
        """Whether a turn is being played (or waits to be) and its result is not shown yet."""
        return self._pending > 0

    async def turns_settled(self) -> None:
        """Wait until every queued turn has been played and shown (for tests and scripts)."""
        await self._settled.wait()

    def on_turn_played(self, message: TurnPlayed) -> None:
        if self._closed:
            return
        self._set_pending(self._pending - 1)
        shown = None
        if message.turn.kind == "say":  # its line was shown when it was sent (on_input_submitted)
            shown = next((e for e in message.events if e.kind == "user_turn" and e.data.get("kind") == "say"), None)
        self._show(message.events, message.view, message.finished, already_shown=shown)
        if self.finished and self.playing:
            self._pause()
        if self._quitting:
            if not self._pending:
                self._finish()
        elif asked_to_quit(message.events):
            self.quit_session()

    def on_turn_failed(self, message: TurnFailed) -> None:
        self._set_pending(0)  # the queue plays nothing more; nobody should wait for it
        raise message.error  # on the UI thread: Textual's crash handling; run_app keeps the log

    async def _press_keys(self, keys: Iterable[str]) -> None:
        # Pilot (tests, snapshots) presses keys through here; a real terminal never does. Waiting for
        # the turns the keys started keeps Pilot tests deterministic without sleeps.
        await super()._press_keys(keys)
        if self.pilot_waits_for_turns:
            await self.turns_settled()

    def _show(self, events: list[Event], view: object, finished: bool, already_shown: Event | None = None) -> None:
        self.events.extend(events)
        self.finished = finished
        for event in events:
            if event is already_shown:
                continue
            text = event_line(event)
            if text is not None:
                self.chat.add(text)
        self.world.refresh_view(view)
        if self.inspector.display:
            self.inspector.update_from(self.events)
        self._update_status()



def warm_up(session: Any) -> None:
    """Load the slow, lazily imported pieces a session may need, so no turn waits for them.

    That is the modules the session names in ``warm_modules`` (pomegranate and torch for RARE take
    several seconds), the WordNet similarity behind name grounding, and WordNet's hypernyms of
    every name in the session's vocabulary (the first grounding would walk them inside a turn). Only imports and caches are
    filled; nothing a session computes depends on whether this has run, so sessions stay
    deterministic.
    """
    import importlib

    for module in getattr(session, "warm_modules", ()):
        importlib.import_module(module)
    from coachbot.dialogue.vocabulary import vocabulary_for, wordnet_similarity  # noqa: PLC0415

    if wordnet_similarity() is None:
        return
    # The names the person may type: the session's own domain, as its parser grounds them.
    domain = getattr(session, "domain", None) or getattr(session, "building", None)
    vocabulary_for(session.scenario, domain).warm_wordnet()


def run_app(session: Any, log_path: Path) -> tuple[Path | None, int]:
    """Run the TUI on ``session`` (or a function making it), logging to ``log_path``.

    Returns the log path (None when the app ended before the session was made: no log) and the
    app's exit code.

    The runner is closed (the log finished) however the app ends: quit, crash or interrupt. Textual
    prints a crash's traceback itself and sets a non-zero return code, which the CLI passes on.
    """
    from coachbot.tui.keys import load_keys  # noqa: PLC0415

    app = CoachApp(session, log_path, keymap=load_keys())  # a bad key file stops here, before the TUI opens
    try:
        app.run()
    finally:
        path = app.close_runner()
    return path, int(app.return_code or 0)
