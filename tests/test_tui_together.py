"""The TUI brought together (issue 7, item 4): turns kept separate and in order, F1 help, the
inspector, light/dark themes and the command palette's commands."""

from __future__ import annotations

import time

from textual import events

from coachbot.scenarios import open_scenario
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

        def slow_step(turn):  # the first RARE move importing torch: the UI thread is busy a while
            time.sleep(0.3)
            return step(turn)

        app.runner.step = slow_step
        # Every key of both lines reaches the app before the first turn has run.
        for ch in [*"why?", "enter", *"where are you?", "enter"]:
            key = {"enter": "enter", "?": "question_mark", " ": "space"}.get(ch, ch)
            app._driver.send_message(events.Key(key, None if key == "enter" else ch))
        for _ in range(20):
            await pilot.pause(0.1)
            if len(says(app)) >= 2:
                break
        assert says(app) == ["why?", "where are you?"]
        assert app.query_one("#say", ChatInput).value == ""
        coach = [e.data.get("intent") for e in app.runner.events if e.kind == "coach_utterance"]
        assert "why" in coach and "where_are_you" in coach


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
    from coachbot.scenarios import SCENARIOS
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
