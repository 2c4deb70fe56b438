"""The terminal UI: keys, chat, status bar, world view rendering, and logs that survive quitting,
crashing and SIGKILL."""

from __future__ import annotations

import functools
import os
import selectors
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest
from textual.app import App

from coachbot.registry import open_scenario
from coachbot.scenarios.evacuation.session import EvacuationSession
from coachbot.session.events import Event
from coachbot.session.reader import read_log
from coachbot.sim.evacuation.building import load_building, parse_building
from coachbot.sim.evacuation.generate import generate_building
from coachbot.tui import app as app_module
from coachbot.tui.app import SPEEDS, ChatInput, CoachApp, run_app
from coachbot.tui.evacuation_view import EvacuationWorldView, render_evacuation
from coachbot.tui.lines import line
from coachbot.tui.world import PlaceholderView, WorldView, world_view_class

REPO = Path(__file__).resolve().parents[1]
SIZE = (80, 24)


def chat_text(app: CoachApp) -> str:
    """Everything in the chat pane as one line (wrapping undone by collapsing whitespace)."""
    return " ".join(" ".join(strip.text for strip in app.chat.lines).split())


def flat(text: str) -> str:
    return " ".join(text.split())


def coach_lines(events: list[Event]) -> list[Event]:
    return [e for e in events if e.kind == "coach_utterance"]


def building40():
    path = REPO / "domains" / "evacuation" / "building40.toml"
    if path.is_file():
        return load_building(path)
    return parse_building(generate_building(np.random.default_rng(1)), "<generated>")


def assert_fits(text, width: int, height: int) -> None:
    rows = text.split("\n")
    assert len(rows) <= height, f"{len(rows)} rows > {height}"
    for row in rows:
        assert row.cell_len <= width, f"{row.cell_len} columns > {width}: {row.plain!r}"


# --------------------------------------------------------------------------- the main walk-through
async def test_app_keys_chat_status_and_quit(tmp_path):
    log = tmp_path / "tui.mcap"
    app = CoachApp(open_scenario("evacuation", seed=0), log)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause()
        runner = app.runner
        # Started, paused, world view focused; the map shows the evacuee and walls.
        assert runner.events and runner.events[0].kind == "session_started"
        assert app.playing is False
        assert isinstance(app.focused, EvacuationWorldView)
        world = app.world.render().plain
        assert "@" in world and "█" in world
        # Chat: the coach's intro (the first coach line) and the TUI's hint.
        intro = coach_lines(runner.events)[0].data["text"]
        assert flat(intro) in chat_text(app)
        assert flat(line("hint")) in chat_text(app)
        assert line("state_paused") in app.status.parts
        assert line("status_step", step=0) in app.status.parts
        assert line("status_log", log=log.name) in app.status.parts

        # n: one world step.
        before = len(runner.events)
        await pilot.press("n")
        new = runner.events[before:]
        assert [e.kind for e in new][:2] == ["user_turn", "world_step"]
        assert sum(e.kind == "world_step" for e in runner.events) == 1
        assert line("status_step", step=1) in app.status.parts
        assert app.world.render().plain.count("@") >= 1

        # Talk: / focuses the input; "why?" + Enter gets a "why" answer in the chat.
        await pilot.press("slash")
        assert isinstance(app.focused, ChatInput)
        before = len(runner.events)
        await pilot.press(*"why?", "enter")
        new = runner.events[before:]
        assert new[0].kind == "user_turn" and new[0].data == {"kind": "say", "text": "why?"}
        whys = [e for e in coach_lines(new) if e.data.get("intent") == "why"]
        assert len(whys) == 1
        assert flat(whys[0].data["text"]) in chat_text(app)
        assert "why?" in chat_text(app)
        assert app.query_one("#say", ChatInput).value == ""
        # Keys typed into the input are text, not commands: "n" did not step the world.
        assert sum(e.kind == "world_step" for e in runner.events) == 1

        # Empty input is ignored.
        before = len(runner.events)
        await pilot.press("space", "space", "enter")
        assert len(runner.events) == before

        # Escape returns to the world view; space toggles autoplay on and off.
        await pilot.press("escape")
        assert isinstance(app.focused, WorldView)
        await pilot.press("space")
        assert app.playing is True and app._timer is not None
        assert line("state_playing") in app.status.parts
        await pilot.press("space")
        assert app.playing is False and app._timer is None
        assert line("state_paused") in app.status.parts

        # ctrl+q quits and the app's result is the log path.
        await pilot.press("ctrl+q")
        await pilot.pause()
    assert app.return_value == log
    contents = read_log(log)
    assert contents.complete, contents.error
    assert len(contents.events) == len(app.runner.events)
    assert [e for _, e in contents.events] == app.runner.events
    assert contents.metadata["coachbot"]["scenario"] == "evacuation"


async def test_nonsense_gets_didnt_catch_and_session_continues(tmp_path):
    app = CoachApp(open_scenario("evacuation", seed=0), tmp_path / "t.mcap")
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("i", *"blorp zzz", "enter")
        runner = app.runner
        last = coach_lines(runner.events)[-1]
        assert last.data["template"].startswith("didnt_catch")
        assert last.data["intent"] == "unknown"
        assert flat(last.data["text"]) in chat_text(app)
        assert not runner.finished
        await pilot.press("escape", "n", "n")
        assert sum(e.kind == "world_step" for e in runner.events) == 2
        assert line("status_step", step=2) in app.status.parts
        await pilot.press("ctrl+q")
    assert read_log(tmp_path / "t.mcap").complete


async def test_saying_quit_exits_and_finishes_the_log(tmp_path):
    log = tmp_path / "q.mcap"
    app = CoachApp(open_scenario("evacuation", seed=0), log)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("n", "enter", *"quit", "enter")
        await pilot.pause()
    ends = [e for e in app.runner.events if e.kind == "episode_end"]
    assert ends and ends[-1].data["outcome"] == "quit"
    assert app.return_value == log
    contents = read_log(log)
    assert contents.complete and len(contents.events) == len(app.runner.events)


async def test_speed_keys_and_ctrl_q(tmp_path):
    app = CoachApp(open_scenario("evacuation", seed=0), tmp_path / "s.mcap")
    async with app.run_test(size=SIZE) as pilot:
        assert app.speed == 0.5
        await pilot.press("plus")
        assert app.speed == 0.25
        assert line("status_speed", speed="0.25") in app.status.parts
        await pilot.press("plus", "plus", "plus")
        assert app.speed == SPEEDS[-1]
        for _ in range(len(SPEEDS) + 1):
            await pilot.press("minus")
        assert app.speed == SPEEDS[0]
        # ctrl+q works from the input too.
        await pilot.press("slash")
        assert isinstance(app.focused, ChatInput)
        await pilot.press("ctrl+q")
        await pilot.pause()
    assert read_log(tmp_path / "s.mcap").complete


async def test_autoplay_stops_at_the_end_and_chat_still_works(tmp_path):
    app = CoachApp(open_scenario("evacuation", seed=0), tmp_path / "a.mcap")
    async with app.run_test(size=SIZE) as pilot:
        for _ in range(4):
            await pilot.press("plus")
        await pilot.press("space")
        # Wait (without any timing assertion) for autoplay to end the episode by itself.
        deadline = time.monotonic() + 60
        while not app.runner.finished and time.monotonic() < deadline:
            await pilot.pause(0.05)
        await pilot.pause()
        assert app.runner.finished
        assert app.playing is False and app._timer is None
        assert line("state_over") in app.status.parts
        end = next(e for e in app.runner.events if e.kind == "episode_end")
        assert f"{end.data['outcome']} after {end.data['steps']} steps" in chat_text(app)
        # Space after the end does not start autoplay; chatting still works.
        await pilot.press("space")
        assert app.playing is False
        before = len(app.runner.events)
        await pilot.press("slash", *"where are you?", "enter")
        assert any(e.data.get("intent") == "where_are_you" for e in coach_lines(app.runner.events[before:]))
        await pilot.press("escape", "ctrl+q")


async def test_layout_fits_80x24_with_a_40x40_building(tmp_path):
    session = EvacuationSession(building40(), seed=0)
    app = CoachApp(session, tmp_path / "b.mcap")
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("n", "n", "n")
        screen = app.screen.region
        for selector in ("#world", "#chat", "#say", "#status", "Footer"):
            region = app.query_one(selector).region
            assert region.width > 0 and region.height > 0, selector
            assert screen.contains_region(region), selector
        world = app.world
        text = world.render()
        assert "@" in text.plain
        assert_fits(text, world.size.width, world.size.height)
        await pilot.press("ctrl+q")


@pytest.mark.parametrize("scenario", ["evacuation", "navigation", "minesweeper"])
async def test_a_large_screen_zooms_the_map_and_widens_the_chat(tmp_path, scenario):
    app = CoachApp(open_scenario(scenario, seed=0), tmp_path / "l.mcap")
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("n")
        small_world, small_chat, small_lines = app.world.size, app.chat.size, len(app.chat.lines)
        await pilot.resize_terminal(160, 48)
        await pilot.pause()
        domain = getattr(app.session, "building", None) or app.session.domain
        # The world view grows: every map cell is drawn 4 columns wide and 2 rows tall.
        assert app.world.size.width >= 4 * domain.width > small_world.width
        rows = app.world.render().plain.split("\n")
        assert len(rows) >= 2 * domain.height and "@" in app.world.render().plain
        assert_fits(app.world.render(), app.world.size.width, app.world.size.height)
        # The chat gets more room, and what it showed is re-wrapped to it: fewer, longer lines.
        assert app.chat.size.width > 1.5 * small_chat.width
        assert len(app.chat.lines) < small_lines
        assert max(len(strip.text.rstrip()) for strip in app.chat.lines) > small_chat.width
        # Back to 80x24: two columns per cell again, everything fits.
        await pilot.resize_terminal(*SIZE)
        await pilot.pause()
        assert app.world.size == small_world
        assert_fits(app.world.render(), app.world.size.width, app.world.size.height)
        assert max(len(strip.text.rstrip()) for strip in app.chat.lines) <= small_chat.width


def test_the_tabletop_is_drawn_zoomed_when_there_is_room():
    from coachbot.tui.tabletop_view import render_tabletop

    session = started(open_scenario("tabletop", seed=0))
    w = session.domain.world
    cols, rows = int(w.width // w.cell), int(w.depth // w.cell)
    big = render_tabletop(session.view(), max_width=4 * cols + 2, max_height=2 * rows + 11)
    small = render_tabletop(session.view(), max_width=2 * cols + 2, max_height=19)
    assert_fits(big, 4 * cols + 2, 2 * rows + 11)
    assert_fits(small, 2 * cols + 2, 19)
    border = next(r for r in big.plain.split("\n") if r.startswith("┌"))
    assert len(border) == 4 * cols + 2
    assert sum(r.startswith("│") for r in big.plain.split("\n")) == 2 * rows
    assert sum(r.startswith("│") for r in small.plain.split("\n")) == rows
    assert "U" in big.plain and "U" in small.plain


# --------------------------------------------------------------------------- world view rendering
def started(session):
    session.start()
    return session


def test_render_tutorial_fits_80x24_and_shows_everything():
    session = started(open_scenario("evacuation", seed=0))
    view = session.view()
    text = render_evacuation(view, max_width=80, max_height=24)
    assert_fits(text, 80, 24)
    plain = text.plain
    b = view.building
    assert plain.count("@") >= 1 and "█" in plain and "F" in plain and "E" in plain
    assert b.name in plain
    # With room for it the whole 10x10 house is drawn zoomed: 4 columns and 2 rows per cell.
    rows = plain.split("\n")
    map_rows = rows[1:1 + 2 * b.height]
    assert all(len(r) == 4 * b.width for r in map_rows)
    r, c = view.position
    assert map_rows[2 * r][4 * c + 1] == "@" and map_rows[2 * r + 1][4 * c:4 * c + 4].strip() == ""
    # In the world view's room at 80x24 (about 20x19) it is two columns per cell: 10 rows of 20.
    small = render_evacuation(view, max_width=2 * b.width, max_height=19).plain.split("\n")
    assert all(len(r) == 2 * b.width for r in small[1:1 + b.height])
    assert small[1 + r][2 * c] == "@"
    # The coach's warning is highlighted, the plan drawn, every legend label present.
    assert view.highlight and view.plan
    warned = [span for span in text.spans if "dark_red" in str(span.style)]
    assert warned
    for key in ("legend_evacuee", "legend_exit", "legend_fire", "legend_plan", "legend_warned"):
        assert line(key) in plain


def test_render_known_and_unknown_exits_differ():
    session = started(open_scenario("evacuation", seed=0))
    view = session.view()
    from dataclasses import replace

    known = render_evacuation(view, max_width=40, max_height=24)
    unknown = render_evacuation(replace(view, known_exits=frozenset()), max_width=40, max_height=24)
    assert known.plain == unknown.plain
    assert [str(s.style) for s in known.spans] != [str(s.style) for s in unknown.spans]


def test_render_40x40_fits_50x20_and_keeps_the_evacuee_in_view():
    from coachbot.session.turns import UserTurn

    session = started(EvacuationSession(building40(), seed=0))
    for _ in range(20):
        if session.finished:
            break
        session.step(UserTurn.tick())
        text = render_evacuation(session.view(), max_width=50, max_height=20)
        assert_fits(text, 50, 20)
        assert "@" in text.plain


@pytest.mark.parametrize("size", [(1, 1), (10, 3), (20, 8), (30, 12), (200, 60)])
def test_render_any_size_fits_and_shows_the_evacuee(size):
    session = started(EvacuationSession(building40(), seed=0))
    text = render_evacuation(session.view(), max_width=size[0], max_height=size[1])
    assert_fits(text, *size)
    assert "@" in text.plain


def test_registry_and_placeholder():
    assert world_view_class("evacuation") is EvacuationWorldView
    assert world_view_class("no-such-scenario") is PlaceholderView


class FakeSession:
    """A minimal session of a scenario with no world view."""

    scenario = "mystery"
    seed = 0
    condition = "coach"

    def __init__(self):
        self.turns = 0

    def start(self):
        return [Event("coach_utterance", 0, {"text": "hello from nowhere", "template": "x.0"})]

    def step(self, turn):
        self.turns += 1
        return [Event("user_turn", self.turns, turn.to_data())]

    @property
    def finished(self):
        return False

    def metadata(self):
        return {"scenario": self.scenario}

    def attachments(self):
        return {}


async def test_unknown_scenario_gets_the_placeholder(tmp_path):
    app = CoachApp(FakeSession(), tmp_path / "m.mcap")
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause()
        assert isinstance(app.world, PlaceholderView)
        assert line("no_world_view", scenario="mystery") in app.world.render().plain
        assert "hello from nowhere" in chat_text(app)
        await pilot.press("n", "ctrl+q")
    assert read_log(tmp_path / "m.mcap").complete


# --------------------------------------------------------------------------- run_app and crashes
def _headless_run(monkeypatch):
    monkeypatch.setattr(CoachApp, "run", functools.partialmethod(App.run, headless=True, size=SIZE))


def test_run_app_returns_the_finished_log_when_a_turn_crashes(tmp_path, monkeypatch):
    _headless_run(monkeypatch)
    session = open_scenario("evacuation", seed=0)
    step = session.step
    calls = []

    def step_then_crash(turn):  # on the worker thread: the second turn raises
        calls.append(turn)
        if len(calls) == 2:
            raise RuntimeError("boom")
        return step(turn)

    session.step = step_then_crash
    mount = CoachApp.on_mount

    def mount_and_play(self):
        mount(self)
        self.play_turn(app_module.UserTurn.tick())
        self.play_turn(app_module.UserTurn.tick())
        self.play_turn(app_module.UserTurn.tick())  # never played: the session stops at the crash

    monkeypatch.setattr(CoachApp, "on_mount", mount_and_play)
    log = tmp_path / "crash.mcap"
    path, code = run_app(session, log)
    assert path == log and code != 0  # the worker's exception crashes the app: a non-zero exit code
    assert len(calls) == 2
    contents = read_log(log)
    assert contents.complete, contents.error
    assert sum(e.kind == "world_step" for _, e in contents.events) == 1


def test_a_ui_crash_during_a_turn_still_logs_every_played_turn(tmp_path, monkeypatch):
    _headless_run(monkeypatch)
    apps = []

    def crash(self):
        apps.append(self)
        self._show(self.runner.start(), None, False)
        for _ in range(3):
            self.play_turn(app_module.UserTurn.tick())
        raise RuntimeError("boom")  # while the worker plays the turns

    monkeypatch.setattr(CoachApp, "on_mount", crash)
    log = tmp_path / "crash.mcap"
    path, code = run_app(open_scenario("evacuation", seed=0), log)
    assert path == log and code != 0
    contents = read_log(log)
    assert contents.complete, contents.error
    # run_app waited for the turn being played (later ones were dropped): the log has all it played.
    assert [e for _, e in contents.events] == apps[0].runner.events


def test_run_app_closes_the_log_when_interrupted(tmp_path, monkeypatch):
    def interrupted(self, *args, **kwargs):
        self.runner.start()
        raise KeyboardInterrupt

    monkeypatch.setattr(CoachApp, "run", interrupted)
    log = tmp_path / "int.mcap"
    with pytest.raises(KeyboardInterrupt):
        run_app(open_scenario("evacuation", seed=0), log)
    contents = read_log(log)
    assert contents.complete and contents.events


KILLED_SCRIPT = textwrap.dedent("""
    import asyncio, sys
    from pathlib import Path
    from coachbot.registry import open_scenario
    from coachbot.tui.app import CoachApp

    async def main(log, turns):
        app = CoachApp(open_scenario("evacuation", seed=0), Path(log))
        async with app.run_test(size=(80, 24)) as pilot:
            for _ in range(turns - 1):
                await pilot.press("n")
            await pilot.press("slash", *"why?", "enter")
            await app.turns_settled()
            print("ready", len(app.runner.events), flush=True)
            await asyncio.sleep(600)

    asyncio.run(main(sys.argv[1], int(sys.argv[2])))
""")


def test_killed_tui_leaves_a_readable_log(tmp_path):
    turns = 5
    log = tmp_path / "killed.mcap"
    script = tmp_path / "run_tui.py"
    script.write_text(KILLED_SCRIPT, encoding="utf-8")
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    proc = subprocess.Popen([sys.executable, str(script), str(log), str(turns)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, env=env, cwd=tmp_path, text=True)
    try:
        sel = selectors.DefaultSelector()
        sel.register(proc.stdout, selectors.EVENT_READ)
        ready = ""
        deadline = time.monotonic() + 120  # only a guard against a hung child, not a measurement
        while not ready.startswith("ready") and time.monotonic() < deadline and proc.poll() is None:
            if sel.select(timeout=1):
                ready = proc.stdout.readline()
        assert ready.startswith("ready"), f"child did not get ready: {proc.stderr.read() if proc.poll() is not None else ''}"
        recorded = int(ready.split()[1])
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == -signal.SIGKILL
    contents = read_log(log)
    assert contents.complete is False
    events = [e for _, e in contents.events]
    assert sum(e.kind == "user_turn" for e in events) >= turns
    assert len(events) >= recorded
    assert any(e.kind == "coach_utterance" and e.data.get("intent") == "why" for e in events)
    meta = contents.metadata["coachbot"]
    assert meta["scenario"] == "evacuation" and meta["seed"] == "0"
    assert "domain.toml" in contents.attachments
