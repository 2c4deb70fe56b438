"""The pieces of :class:`~coachbot.tui.app.CoachApp`, by concern (no class over 250 lines).

Each is a mixin the app class combines; none has state of its own, all read and write the app's
(``self.playing``, ``self._pending``, the widgets...), so the behaviour is the app's as before:

- :class:`StatusLine`: the status bar's parts (step, score, playing, thinking, the log);
- :class:`Playback`: autoplay, one step, the speed;
- :class:`ChatActions`: the chat input: typing on the map starts a line, a sent line is shown at once;
- :class:`Panels`: F1 help, F2 inspector, F3 theme and the command palette's entries;
- :class:`Quitting`: quit, with a short grace for the turn being played, and closing the log.
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

from rich.text import Text
from textual import events
from textual.app import SystemCommand
from textual.screen import Screen
from textual.widgets import Input

from coachbot.session.events import Event
from coachbot.session.printer import event_line
from coachbot.session.turns import UserTurn
from coachbot.tui.help_screen import HelpScreen, help_lines
from coachbot.tui.lines import line
from coachbot.tui.world import WorldView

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


class StatusLine:
    """The status bar's parts, from the events shown so far."""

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
            if self.warming:  # the turn may be waiting for the models the warm-up thread loads
                parts.insert(0, line("state_loading_models"))
            parts.insert(0, line("state_thinking") if self._pending == 1
                         else line("state_thinking_queued", waiting=self._pending - 1))
        if not self.ready:
            parts.insert(0, line("state_getting_ready"))
        if self.log_path is not None:
            parts.append(line("status_log", log=self.log_path.name))
        self.status.set_parts(parts)


class Playback:
    """Autoplay, one step, faster and slower."""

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


class ChatActions:
    """The chat input: the map's keys, the typed lines and the TUI's own notes."""

    def note(self, text: str) -> None:
        """A line of the TUI's own (not part of the session or its log)."""
        self.chat.add(Text(text, style=NOTE_STYLE))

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

    def on_input_submitted(self, message: Input.Submitted) -> None:
        text = message.value.strip()  # ChatInput has already cleared itself
        if not text or self._closed or self._quitting:
            return
        # Shown at once, even while other turns are played: the person sees the line was taken.
        self.chat.add(event_line(Event("user_turn", 0, {"kind": "say", "text": text})))
        self.play_turn(UserTurn.say(text))


class Panels:
    """F1 help, the inspector, the theme and the command palette."""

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


class Quitting:
    """Quit: stop, give the turn being played a short grace, close the log and exit."""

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
