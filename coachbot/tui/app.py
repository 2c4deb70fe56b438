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
from textual.app import App, ComposeResult, SystemCommand
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.screen import Screen
from textual.timer import Timer
from textual.widget import Widget
from textual.widgets import Footer, Input, RichLog

from coachbot.session.events import Event
from coachbot.session.printer import event_line
from coachbot.session.turns import UserTurn
from coachbot.tui.help_screen import HelpScreen, help_lines
from coachbot.tui.inspector import Inspector
from coachbot.tui.lines import line
from coachbot.tui.turn_queue import (OpenFailed, SessionOpened, TurnFailed, TurnPlayed, TurnQueue, asked_to_quit,
                                     in_background, session_view)
from coachbot.tui.world import LoadingView, WorldView, world_view_for

if TYPE_CHECKING:  # the log writer brings numpy and mcap: imported once a session is there
    from coachbot.session.runner import SessionRunner

#: Autoplay speeds, seconds per step, slowest first; ``+`` moves right, ``-`` left.
SPEEDS = (2.0, 1.0, 0.5, 0.25, 0.1)
DEFAULT_SPEED = 0.5
#: Style of the TUI's own chat lines (hints), distinct from the coach's, the user's and the system's.
NOTE_STYLE = "italic yellow"
STATUS_SEPARATOR = " │ "
#: App-wide keys (binding id -> default key), remappable through :mod:`coachbot.tui.keys` like the
#: world view's own (:class:`~coachbot.tui.world.WorldView`).
APP_KEYS = {"help": "f1", "inspector": "f2", "theme": "f3", "quit": "ctrl+q"}
PALETTE_KEY = "ctrl+p"
#: The two themes ``toggle_theme`` switches between (Textual's built-in themes).
THEMES = ("textual-dark", "textual-light")
#: Seconds a quit waits for the turn being played before it leaves it unfinished (and unlogged).
QUIT_GRACE = 0.3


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


class CoachApp(App[Path | None]):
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
        # Load what a later turn may need (WordNet for grounding names) while the user reads.
        session = self.session
        in_background(lambda: warm_up(session), "coachbot-warm-up")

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

    def note(self, text: str) -> None:
        """A line of the TUI's own (not part of the session or its log)."""
        self.chat.add(Text(text, style=NOTE_STYLE))

    def _update_status(self) -> None:
        step, score = 0, 0.0
        for event in self.events:
            if event.kind == "world_step":
                step = int(event.data.get("step", step + 1))
                score += float(event.data.get("reward", 0.0))
        if self.playing:
            state = line("state_playing")
        elif self.finished:
            state = line("state_over")
        else:
            state = line("state_paused")
        parts = [line("status_step", step=step), line("status_score", score=f"{score:g}"), state,
                 line("status_speed", speed=f"{self.speed:g}")]
        if self._quitting:
            parts.insert(0, line("state_finishing"))
        elif self._pending and self.ready:
            parts.insert(0, line("state_thinking") if self._pending == 1
                         else line("state_thinking_queued", waiting=self._pending - 1))
        if not self.ready:
            parts.insert(0, line("state_getting_ready"))
        if self.log_path is not None:
            parts.append(line("status_log", log=self.log_path.name))
        self.status.set_parts(parts)

    # ------------------------------------------------------------------ autoplay
    def _start_autoplay(self) -> None:
        self._stop_timer()
        self.playing = True
        self._timer = self.set_interval(self.speed, self._autoplay_tick)
        self._update_status()

    def _stop_timer(self) -> None:
        if self._timer is not None:
            self._timer.stop()
            self._timer = None

    def _pause(self) -> None:
        self._stop_timer()
        self.playing = False
        self._update_status()

    def _autoplay_tick(self) -> None:
        if self.finished or self._closed:
            self._pause()
            return
        if self._pending:  # the last step is still being played: don't pile ticks up behind it
            return
        self.play_turn(UserTurn.tick())

    # ------------------------------------------------------------------ actions
    def action_toggle_play(self) -> None:
        if self.playing:
            self._pause()
        elif self.finished:
            self.note(line("already_over"))
        else:
            self._start_autoplay()

    def action_step_once(self) -> None:
        """Pause autoplay and advance the world one step (after the end the coach says it's over)."""
        if self.playing:
            self._pause()
        self.play_turn(UserTurn.tick())

    def action_faster(self) -> None:
        self._set_speed(min(self.speed_index + 1, len(SPEEDS) - 1))

    def action_slower(self) -> None:
        self._set_speed(max(self.speed_index - 1, 0))

    def _set_speed(self, index: int) -> None:
        self.speed_index = index
        if self.playing:
            self._start_autoplay()  # restart the timer at the new interval
        else:
            self._update_status()

    def action_talk(self) -> None:
        self.say.focus()

    def action_focus_world(self) -> None:
        self._typing = False
        self.world.focus()

    def typing(self, event: events.Key, world: WorldView) -> bool:
        """Called by the world view for each key it gets: take it for the chat input if it is typing.

        A printable key that is not a map key starts a line; once started (or while the input holds
        text the person has not left with Escape) every key goes to the input, map key or not, so a
        line such as "quick question" or "where are you?" never quits or pauses. Returns whether the
        key was taken.
        """
        say = self.say
        printable = bool(event.is_printable and event.character)
        if not (self._typing or (printable and not world.map_key(event.key))):
            return False
        self._typing = True
        say.focus()
        say.post_message(events.Key(event.key, event.character))
        return True

    def on_input_changed(self, message: Input.Changed) -> None:
        if message.value:
            self._typing = True

    def action_help(self) -> None:
        """F1: what can be asked in this scenario, as a modal (Escape closes it)."""
        if isinstance(self.screen, HelpScreen):
            return
        if self.session is None:
            self.note(line("getting_ready"))
            return
        keys = {**APP_KEYS, **self.keymap}
        shown = {"inspector": keys["inspector"], "theme": keys["theme"], "palette": PALETTE_KEY, "help": keys["help"]}
        self.push_screen(HelpScreen(help_lines(self.session, shown)))

    def action_toggle_inspector(self) -> None:
        """Show or hide the inspector (the numbers behind the coach's last decision)."""
        panel = self.inspector
        panel.display = not panel.display
        if panel.display:
            panel.update_from(self.events)

    def action_toggle_theme(self) -> None:
        """Switch between the dark and the light theme."""
        self.theme = THEMES[1] if self.theme == THEMES[0] else THEMES[0]

    def get_system_commands(self, screen: Screen) -> Iterable[SystemCommand]:
        """The command palette's entries: the app's own actions, then Textual's (keys, screenshot...)."""
        yield SystemCommand(line("cmd_play"), line("cmd_play_help"), self.action_toggle_play)
        yield SystemCommand(line("cmd_step"), line("cmd_step_help"), self.action_step_once)
        yield SystemCommand(line("cmd_faster"), line("cmd_faster_help"), self.action_faster)
        yield SystemCommand(line("cmd_slower"), line("cmd_slower_help"), self.action_slower)
        yield SystemCommand(line("cmd_inspector"), line("cmd_inspector_help"), self.action_toggle_inspector)
        yield SystemCommand(line("cmd_help"), line("cmd_help_help"), self.action_help)
        yield SystemCommand(line("cmd_theme"), line("cmd_theme_help"), self.action_toggle_theme)
        yield SystemCommand(line("cmd_quit"), line("cmd_quit_help"), self.quit_session)
        for command in super().get_system_commands(screen):
            if command.title not in ("Quit", "Theme"):  # ours end the session properly / toggle light-dark
                yield command

    async def action_quit(self) -> None:
        self.quit_session()

    def quit_session(self) -> None:
        """Stop autoplay, drop the turns still waiting, finish the log and exit with its path.

        A turn being played gets :data:`QUIT_GRACE` seconds to finish (without blocking the UI), so
        its events are logged; a slower one is left unfinished and unlogged, and the app exits.
        """
        self._pause()
        self._set_pending(self._pending - self.turns.drop_waiting())
        if self._pending:
            if not self._quitting:
                self._quitting = True
                self._update_status()
                self.set_timer(QUIT_GRACE, self._finish)
            return
        self._finish()

    def _finish(self) -> None:
        if self._closed:
            return
        path = self.close_runner(timeout=0)
        if path is None and self.log_path is not None and not self.log_path.exists():
            self.exit(None, message=Text(line("quit_before_ready"), style="dim"))
            return
        self.exit(path, message=Text(line("quit_confirmation"), style="dim"))

    def close_runner(self, timeout: float = QUIT_GRACE) -> Path | None:
        """Finish the log (idempotent): wait (at most ``timeout`` s) for the turn being played, drop the others."""
        self._closed = True
        try:
            self.turns.close(timeout)
        finally:  # a second Ctrl-C while the last turn finishes must still close the log
            runner = self.runner if self.runner is not None else self.turns.runner
            path = runner.close() if runner is not None else None
        return path

    # ------------------------------------------------------------------ input
    def on_input_submitted(self, message: Input.Submitted) -> None:
        text = message.value.strip()  # ChatInput has already cleared itself
        if not text or self._closed or self._quitting:
            return
        # Shown at once, even while other turns are played: the person sees the line was taken.
        self.chat.add(event_line(Event("user_turn", 0, {"kind": "say", "text": text})))
        self.play_turn(UserTurn.say(text))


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
