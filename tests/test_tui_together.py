"""The TUI brought together: turns kept separate and in order, F1 help, the
inspector, light/dark themes and the command palette's commands."""

from __future__ import annotations

import asyncio
import threading
import time

import pytest
from textual import events

from coachbot.registry import open_scenario
from coachbot.session.events import Event
from coachbot.session.reader import read_log
from coachbot.session.replay import replay_log
from coachbot.tui.app import APP_KEYS, PALETTE_KEY, THEMES, ChatInput, CoachApp
from coachbot.tui.help_screen import HelpScreen, help_lines
from coachbot.tui.inspector import Inspector, inspector_lines, summary
from coachbot.tui.lines import line
from coachbot.tui.world import WorldView

SIZE = (80, 24)
KEYS = {"inspector": "f2", "theme": "f3", "palette": "ctrl+p", "help": "f1"}


def says(app: CoachApp) -> list[str]:
    return [e.data["text"] for e in app.runner.events if e.kind == "user_turn" and e.data.get("kind") == "say"]


async def test_lines_typed_during_a_slow_turn_stay_separate_and_in_order(tmp_path):
    app = CoachApp(open_scenario("evacuation", seed=0), tmp_path / "t.mcap")
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause()
        await pilot.press("slash")
        assert isinstance(app.focused, ChatInput)
        step = app.runner.step

        def slow_step(turn):  # the first RARE move importing torch: the worker is busy a while
            time.sleep(0.3)
            return step(turn)

        app.runner.step = slow_step
        # Every key of both lines reaches the app before the first turn has been played.
        for ch in [*"why?", "enter", *"where are you?", "enter"]:
            key = {"enter": "enter", "?": "question_mark", " ": "space"}.get(ch, ch)
            app._driver.send_message(events.Key(key, None if key == "enter" else ch))
        for _ in range(50):
            await pilot.pause(0.1)
            if len(says(app)) >= 2 and not app.thinking:
                break
        assert says(app) == ["why?", "where are you?"]
        assert app.query_one("#say", ChatInput).value == ""
        coach = [e.data.get("intent") for e in app.runner.events if e.kind == "coach_utterance"]
        assert "why" in coach and "where_are_you" in coach


async def test_a_slow_turn_does_not_block_the_ui(tmp_path):
    """While a turn is played the UI answers keys (F1, F2, typing); what is typed queues in order."""
    app = CoachApp(open_scenario("evacuation", seed=0), tmp_path / "t.mcap")
    app.pilot_waits_for_turns = False  # this test waits for the turns itself
    playing, release = threading.Event(), threading.Event()
    step = app.runner.step

    def held_step(turn):  # on the worker thread: "why?" takes until the test lets it go
        if turn.text == "why?":
            playing.set()
            release.wait(timeout=60)  # a guard against a hung test, not a measurement
        return step(turn)

    app.runner.step = held_step
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause()
        await pilot.press("slash", *"why?", "enter")
        assert await asyncio.to_thread(playing.wait, 60)
        # The turn is being played; the UI says so and keeps working.
        assert app.thinking and line("state_thinking") in app.status.parts
        await pilot.press(*"where are you?", "enter")  # typed during the turn: queued behind it
        assert line("state_thinking_queued", waiting=1) in app.status.parts
        await pilot.press("escape", "n")  # a world step queues too
        await pilot.press(APP_KEYS["help"])
        assert isinstance(app.screen, HelpScreen)
        await pilot.press("escape")
        await pilot.press(APP_KEYS["inspector"])
        assert app.query_one("#inspector", Inspector).display is True
        assert says(app) == [] and app.thinking  # nothing has come back yet
        release.set()
        await app.turns_settled()
        await pilot.pause()
        assert not app.thinking and not any("thinking" in part for part in app.status.parts)
        turns = [e.data for e in app.runner.events if e.kind == "user_turn"]
        assert turns == [{"kind": "say", "text": "why?"}, {"kind": "say", "text": "where are you?"}, {"kind": "tick"}]
        assert app.events == app.runner.events  # every result was shown, in order
        coach = [e.data.get("intent") for e in app.events if e.kind == "coach_utterance"]
        assert coach.index("why") < coach.index("where_are_you")
        assert line("status_step", step=1) in app.status.parts
        await pilot.press("ctrl+q")
    assert read_log(tmp_path / "t.mcap").complete
    assert replay_log(tmp_path / "t.mcap").identical  # same seed, same turns: the same events


async def test_quitting_during_a_slow_turn_exits_at_once_and_logs_only_finished_turns(tmp_path):
    # Quit used to wait for the turn being played (17 s for a first RARE move). Now it
    # gives it a short grace, then leaves it unfinished: the log is complete without it.
    log = tmp_path / "q.mcap"
    app = CoachApp(open_scenario("evacuation", seed=0), log)
    app.pilot_waits_for_turns = False
    playing, release = threading.Event(), threading.Event()
    step = app.runner.step

    def held_step(turn):
        if turn.kind == "say":
            playing.set()
            release.wait(timeout=60)
        return step(turn)

    app.runner.step = held_step
    try:
        async with app.run_test(size=SIZE) as pilot:
            await pilot.pause()
            await pilot.press("n")
            await app.turns_settled()
            await pilot.press("slash", *"why?", "enter")
            assert await asyncio.to_thread(playing.wait, 60)
            await pilot.press("slash", *"where are you?", "enter", "ctrl+q")  # the second line is dropped
            assert line("state_finishing") in app.status.parts
            while app.is_running:  # the held turn never ends while the app runs: it exits anyway
                await pilot.pause(0.05)
    finally:
        release.set()
    assert app.return_value == log
    contents = read_log(log)
    assert contents.complete
    assert [e.data for _, e in contents.events if e.kind == "user_turn"] == [{"kind": "tick"}]


# --------------------------------------------------------------------------- a conversation in every scenario
def flat(text: str) -> str:
    return " ".join(text.split())


def chat_text(app: CoachApp) -> str:
    return flat(" ".join(strip.text for strip in app.chat.lines))


async def say(pilot, app: CoachApp, text: str) -> list[Event]:
    """Type ``text`` into the chat and send it; check the chat shows it, then the coach's reply.

    Returns the coach's lines of that turn (the assertions are on their intents, not their words).
    """
    if not isinstance(app.focused, ChatInput):
        await pilot.press("slash")
    before = len(app.events)
    await pilot.press(*text, "enter")
    new = app.events[before:]
    assert new and new[0].kind == "user_turn" and new[0].data == {"kind": "say", "text": text}
    replies = [e for e in new if e.kind == "coach_utterance"]
    assert replies, f"no coach reply to {text!r}"
    chat = chat_text(app)
    mine = chat.rindex(flat(f"you › {text}"))  # the user's line (printer.event_line's prefix)
    assert flat(replies[-1].data["text"]) in chat[mine:], f"the reply to {text!r} is not shown after it"
    return replies


def intents(replies: list[Event]) -> set[str | None]:
    return {e.data.get("intent") for e in replies}


async def press_on_map(pilot, app: CoachApp, *keys: str) -> None:
    if isinstance(app.focused, ChatInput):
        await pilot.press("escape")
    await pilot.press(*keys)


#: Per scenario: what to do (("key", k) on the map, or a line to say) and the intent the reply must
#: have (None: any reply; the words are other helpers' to change).
CONVERSATIONS = {
    "evacuation": [("key", "n"), ("why?", "why"), ("where are you?", "where_are_you"), ("help", "help"),
                   ("key", "n"), ("why not the front door?", None), ("repeat", "repeat")],
    "minesweeper": [("north", None), ("why?", "why"), ("where are you?", "where_are_you"), ("help", "help"),
                    ("defuse", None), ("key", "n")],
    "treasure": [("key", "n"), ("why?", "why"), ("where are you?", "where_are_you"), ("east", None),
                 ("dig", None), ("help", "help")],
    "sudoku": [("key", "1"), ("why?", "why"), ("help", "help"), ("return", None), ("key", "n"),
               ("where are you?", "where_are_you")],
    "two-rewards": [("key", "n"), ("up", "move"), ("why?", "why"), ("where are you?", "where_are_you"),
                    ("help", "help")],
    "navigation": [("key", "n"), ("why?", "why"), ("where are you?", "where_are_you"), ("help", "help"),
                   ("key", "n")],
    "fire-rescue": [("key", "n"), ("why?", "why"), ("where are you?", "where_are_you"), ("help", "help"),
                    ("key", "n")],
    "cleaning": [("key", "n"), ("why?", "why"), ("where are you?", "where_are_you"), ("help", "help"),
                 ("key", "n")],
}


@pytest.mark.parametrize("scenario", sorted(CONVERSATIONS))
async def test_a_conversation_in_every_scenario(tmp_path, scenario):
    log = tmp_path / "c.mcap"
    app = CoachApp(open_scenario(scenario, seed=0), log)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause()
        for what, expected in CONVERSATIONS[scenario]:
            if what == "key":
                before = len(app.events)
                await press_on_map(pilot, app, expected)
                assert any(e.kind == "user_turn" for e in app.events[before:]), f"key {expected!r} played no turn"
                continue
            replies = await say(pilot, app, what)
            if expected is not None:
                assert expected in intents(replies), (what, [e.data.get("template") for e in replies])
        assert app.events == app.runner.events
        await press_on_map(pilot, app, "ctrl+q")
    assert read_log(log).complete and replay_log(log).identical


async def test_a_tabletop_conversation_explain_then_answer(tmp_path):
    log = tmp_path / "t.mcap"
    app = CoachApp(open_scenario("tabletop", seed=0), log)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause()
        assert intents(await say(pilot, app, "help")) == {"help"}
        await press_on_map(pilot, app)
        for _ in range(30):  # watch the run until it fails and the coach asks what went wrong
            if app.world.snapshot.phase != "watching":
                break
            await pilot.press("n")
        assert app.world.snapshot.phase == "asking"
        await pilot.pause()
        assert isinstance(app.focused, ChatInput)  # the view paused and gave the input focus
        await say(pilot, app, "you spilled it, keep the cup level")
        assert "why" in intents(await say(pilot, app, "why?"))
        session = app.runner.session
        answers = []
        while app.world.snapshot.phase == "asking" and len(answers) < 10:
            answers.append("yes" if session.oracle.answer(session.pending) else "no")
            await say(pilot, app, answers[-1])
        assert answers and app.world.snapshot.phase != "asking"
        await press_on_map(pilot, app, "ctrl+q")
    assert read_log(log).complete and replay_log(log).identical


class TalkingSession:
    """A minimal session whose every turn gets a coach line and a system line."""

    scenario = "mystery"
    seed = 0
    condition = "coach"
    finished = False

    def __init__(self):
        self.turns = 0

    def start(self):
        return [Event("coach_utterance", 0, {"text": "hello there", "template": "x.0"})]

    def step(self, turn):
        self.turns += 1
        return [Event("user_turn", self.turns, turn.to_data()),
                Event("coach_utterance", self.turns, {"text": f"answer {self.turns}", "template": "x.0"}),
                Event("system_message", self.turns, {"text": "a simulated note"})]

    def metadata(self):
        return {"scenario": self.scenario}

    def attachments(self):
        return {}


async def test_chat_styles_coach_user_and_system_lines_differently(tmp_path):
    app = CoachApp(TalkingSession(), tmp_path / "t.mcap")
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause()
        await say(pilot, app, "why?")
        styles = {}
        for strip in app.chat.lines:
            who = next((w for w, mark in (("coach", "coach ›"), ("user", "you   ›"), ("system", "a simulated"),
                                          ("note", line("hint")[:20])) if strip.text.startswith(mark)), None)
            if who is not None:
                styles[who] = str(next(seg.style for seg in strip if seg.text.strip()))
        assert set(styles) == {"coach", "user", "system", "note"}
        assert len(set(styles.values())) == 4, styles


async def test_f1_help_lists_the_scenario_moves_and_escape_closes_it(tmp_path):
    app = CoachApp(open_scenario("two-rewards", seed=0), tmp_path / "t.mcap")
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause()
        await pilot.press(APP_KEYS["help"])
        assert isinstance(app.screen, HelpScreen)
        shown = " ".join(str(s.render()) for s in app.screen.query("Static"))
        assert line("help_moves_grid") in shown and line("help_shared") in shown
        before = len(app.runner.events)
        await pilot.press("n")  # world keys don't reach the world under the help
        assert len(app.runner.events) == before
        await pilot.press("escape")
        assert not isinstance(app.screen, HelpScreen)
        assert isinstance(app.focused, WorldView)


def test_help_text_follows_the_scenario_grammar():
    evac = " ".join(help_lines(open_scenario("evacuation", seed=0), KEYS))
    assert line("help_moves_none") in evac and "Names the coach knows here:" in evac
    assert line("help_moves_search") in " ".join(help_lines(open_scenario("treasure", seed=0), KEYS))
    assert line("help_moves_sudoku") in " ".join(help_lines(open_scenario("sudoku", seed=0), KEYS))
    assert line("help_moves_explain") in " ".join(help_lines(open_scenario("tabletop", seed=0), KEYS))


async def test_inspector_toggles_and_shows_the_last_decision(tmp_path):
    app = CoachApp(open_scenario("evacuation", seed=0), tmp_path / "t.mcap")
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause()
        panel = app.query_one("#inspector", Inspector)
        assert panel.display is False
        await pilot.press(APP_KEYS["inspector"])
        assert panel.display is True
        await pilot.press("n")
        decision = [e for e in app.runner.events if e.kind == "decision"][-1]
        assert str(decision.data["reason"]) in panel.plain
        assert f"plan_return: {decision.data['numbers']['plan_return']:.4g}" in panel.plain
        # 80x24 still shows the world and the chat beside the inspector.
        assert app.world.size.width > 0 and app.chat.size.width > 0 and panel.size.width > 0
        await pilot.press(APP_KEYS["inspector"])
        assert panel.display is False


def test_inspector_summaries_for_each_family():
    from coachbot.session.turns import UserTurn

    s = open_scenario("treasure", seed=0)
    evs = s.start() + s.step(UserTurn.tick())
    text = "\n".join(t.plain for t in inspector_lines(evs))
    d = [e for e in evs if e.kind == "decision"][-1].data["numbers"]
    assert summary(d) in text and "V(J)" in text
    s = open_scenario("two-rewards", seed=0)
    evs = s.start() + s.step(UserTurn.say("up"))
    text = "\n".join(t.plain for t in inspector_lines(evs))
    assert "comprehension at turn" in text and "p " in text
    assert summary({"case": 1, "targets": 2, "objective": 12.0}) == line("inspector_spear", case=1, targets=2, objective="12")
    assert summary({"x": 1}) is None
    assert line("inspector_empty") in "\n".join(t.plain for t in inspector_lines([]))


async def test_theme_toggles_and_palette_has_the_app_commands(tmp_path):
    app = CoachApp(open_scenario("evacuation", seed=0), tmp_path / "t.mcap")
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause()
        first = app.theme
        await pilot.press(APP_KEYS["theme"])
        assert app.theme != first and app.theme in THEMES
        await pilot.press(APP_KEYS["theme"])
        assert app.theme == first == THEMES[0]  # the default is the dark theme; two toggles come back to it
        titles = [c.title for c in app.get_system_commands(app.screen)]
        for key in ("cmd_play", "cmd_step", "cmd_faster", "cmd_slower", "cmd_inspector", "cmd_help", "cmd_theme",
                    "cmd_quit"):
            assert line(key) in titles
        # The step command steps the world like n does.
        step = next(c for c in app.get_system_commands(app.screen) if c.title == line("cmd_step"))
        step.callback()
        await app.turns_settled()
        assert sum(e.kind == "world_step" for e in app.runner.events) == 1
        # The palette opens with ctrl+p, and the footer still shows "Quit" at 80 columns.
        await pilot.press(PALETTE_KEY)
        from textual.command import CommandPalette

        assert isinstance(app.screen, CommandPalette)
        await pilot.press("escape")
        assert not isinstance(app.screen, CommandPalette)


# --------------------------------------------------------------------------- remappable keys
def test_key_file_is_validated_with_the_file_and_key_named(tmp_path, monkeypatch):
    import pytest

    from coachbot.errors import DomainError
    from coachbot.tui.keys import load_keys, parse_keys

    good = tmp_path / "keys.toml"
    good.write_text('[keys]\nplay = "p"\nstep = "s, n"\n')
    monkeypatch.setenv("COACHBOT_KEYS", str(good))
    assert load_keys() == {"play": "p", "step": "s,n"}
    with pytest.raises(DomainError) as err:
        parse_keys('[keys]\njump = "j"\n', "k.toml")
    assert "k.toml" in str(err.value) and "jump" in str(err.value) and "play" in str(err.value)
    with pytest.raises(DomainError, match="keys.play"):
        parse_keys('[keys]\nplay = "two words"\n', "k.toml")
    with pytest.raises(DomainError, match="keys"):
        parse_keys('play = "p"\n', "k.toml")
    with pytest.raises(DomainError, match="not valid TOML"):
        parse_keys("[keys\n", "k.toml")
    monkeypatch.setenv("COACHBOT_KEYS", str(tmp_path / "missing.toml"))
    with pytest.raises(DomainError, match="not found"):
        load_keys()
    monkeypatch.delenv("COACHBOT_KEYS")
    monkeypatch.delenv("XDG_CONFIG_HOME", raising=False)
    monkeypatch.setenv("HOME", str(tmp_path))
    assert load_keys() == {}  # no file at the default place: the defaults


async def test_remapped_keys_drive_the_app(tmp_path):
    app = CoachApp(open_scenario("evacuation", seed=0), tmp_path / "t.mcap", keymap={"step": "s", "inspector": "f6"})
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause()
        await pilot.press("s")
        assert sum(e.kind == "world_step" for e in app.runner.events) == 1
        await pilot.press("n")  # the old key no longer steps
        assert sum(e.kind == "world_step" for e in app.runner.events) == 1
        await pilot.press("f6")
        assert app.query_one("#inspector", Inspector).display is True
        await pilot.press(APP_KEYS["help"])
        assert "f6 inspector" in " ".join(str(s.render()) for s in app.screen.query("Static"))


# --------------------------------------------------------------------------- the scenario picker
async def test_picker_lists_the_registry_and_returns_the_choice():
    from coachbot.registry import SCENARIOS
    from coachbot.tui.picker import PickerApp, picker_targets

    targets = [t for t, _ in picker_targets()]
    assert [t for t in targets if ":" not in t] == list(SCENARIOS)
    app = PickerApp()
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause()
        await pilot.press("down", "enter")
    assert app.return_value == targets[1]
    app = PickerApp()
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("escape")
    assert app.return_value is None
