"""The TUI brought together (issue 7, item 4): turns kept separate and in order, F1 help, the
inspector, light/dark themes and the command palette's commands."""

from __future__ import annotations

import time

from textual import events

from coachbot.scenarios import open_scenario
from coachbot.tui.app import APP_KEYS, THEMES, ChatInput, CoachApp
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
        await pilot.press(APP_KEYS["toggle_inspector"])
        assert panel.display is True
        await pilot.press("n")
        decision = [e for e in app.runner.events if e.kind == "decision"][-1]
        assert f"reason" not in panel.plain.split("\n")[0]
        assert str(decision.data["reason"]) in panel.plain
        assert f"plan_return: {decision.data['numbers']['plan_return']:.4g}" in panel.plain
        # 80x24 still shows the world and the chat beside the inspector.
        assert app.world.size.width > 0 and app.chat.size.width > 0 and panel.size.width > 0
        await pilot.press(APP_KEYS["toggle_inspector"])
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
        await pilot.press(APP_KEYS["toggle_theme"])
        assert app.theme != first and app.theme in THEMES
        await pilot.press(APP_KEYS["toggle_theme"])
        assert app.theme == THEMES[0] if first not in THEMES else app.theme == first
        titles = [c.title for c in app.get_system_commands(app.screen)]
        for key in ("cmd_play", "cmd_step", "cmd_faster", "cmd_slower", "cmd_inspector", "cmd_help", "cmd_theme",
                    "cmd_quit"):
            assert line(key) in titles
        # The step command steps the world like n does.
        step = next(c for c in app.get_system_commands(app.screen) if c.title == line("cmd_step"))
        step.callback()
        assert sum(e.kind == "world_step" for e in app.runner.events) == 1
        # The palette opens with ctrl+p, and the footer still shows "Quit" at 80 columns.
        await pilot.press(APP_KEYS["command_palette"])
        from textual.command import CommandPalette

        assert isinstance(app.screen, CommandPalette)
        await pilot.press("escape")
        assert not isinstance(app.screen, CommandPalette)
