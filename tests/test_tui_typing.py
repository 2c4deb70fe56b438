"""Typed lines are never lost nor taken as map keys.

The repro of the issue: in the tabletop, after a repair ("Fixed!") the focus went back to the map,
so the next typed line ran as map keys ("q" quit the session, spaces toggled autoplay). Now the
focus stays in the chat input after every phase change, a printable key typed on the map starts a
line instead of being dropped, and a line sent while a turn is being played shows at once.
"""

from __future__ import annotations

import asyncio
import threading

import pytest

from coachbot.registry import SCENARIOS, open_scenario
from coachbot.session.reader import read_log
from coachbot.session.replay import replay_log
from coachbot.tui.app import ChatInput, CoachApp
from coachbot.tui.world import WorldView

SIZE = (80, 24)
#: The issue's line: its "q" quit the app, its spaces toggled autoplay.
QUESTION = "quick question: why did that work?"
#: A line typed straight on the map: its first key is not a map key, its "q", "n", "i" and spaces are.
ON_MAP = "so quick question, is it fine?"


def chat_text(app: CoachApp) -> str:
    return " ".join(" ".join(strip.text for strip in app.chat.lines).split())


def said(app: CoachApp) -> list[str]:
    return [e.data["text"] for e in app.runner.events if e.kind == "user_turn" and e.data.get("kind") == "say"]


async def send(pilot, text: str) -> None:
    await pilot.press(*text, "enter")


async def watch_until_asked(app: CoachApp, pilot) -> None:
    """Step the tabletop run until it fails and the coach asks what went wrong."""
    for _ in range(40):
        if app.world.snapshot.phase != "watching":
            break
        await pilot.press("n")
    assert app.world.snapshot.phase == "asking"


async def answer_until_repaired(app: CoachApp, pilot) -> None:
    """Answer the coach's questions as the person would (yes, no or a number) until the phase changes."""
    session = app.runner.session
    for _ in range(20):
        if app.world.snapshot.phase != "asking":
            break
        await send(pilot, str(session.oracle.answer(session.pending)))
    assert app.world.snapshot.phase != "asking"  # repaired (or given up on): the phase changed


async def test_the_issue_repro_after_a_tabletop_repair_keeps_the_app_and_the_line(tmp_path):
    log = tmp_path / "t.mcap"
    app = CoachApp(open_scenario("tabletop:handoff", seed=0), log)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause()
        await watch_until_asked(app, pilot)
        await pilot.pause()
        assert isinstance(app.focused, ChatInput)
        await send(pilot, "keep the cup upright")
        await answer_until_repaired(app, pilot)  # repaired: the new run plays
        await pilot.pause()
        assert isinstance(app.focused, ChatInput)  # the focus stayed in the input
        await send(pilot, QUESTION)
        await pilot.pause()
        assert app.is_running
        assert said(app)[-1] == QUESTION
        assert QUESTION in chat_text(app)
        app._pause()
        await pilot.press("ctrl+q")
    assert read_log(log).complete and replay_log(log).identical


#: An explanation that gets each tabletop task repaired (from domains/tabletop/explanations.tsv).
REPAIRS = {"tabletop:handoff": "keep the cup upright", "tabletop:cleaning": "keep the laptop dry",
           "tabletop:pouring": "pour the water into the bowl, not onto the table"}


@pytest.mark.parametrize("target", sorted(REPAIRS))
async def test_a_line_right_after_each_tabletop_repair_reaches_the_chat(tmp_path, target):
    # In every tabletop task: after the repair the next line is a line, not map keys.
    log = tmp_path / "t.mcap"
    app = CoachApp(open_scenario(target, seed=0), log)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause()
        await watch_until_asked(app, pilot)
        await send(pilot, REPAIRS[target])
        await answer_until_repaired(app, pilot)
        await send(pilot, QUESTION)  # straight after the phase change, no pause
        await pilot.pause()
        assert app.is_running and isinstance(app.focused, ChatInput)
        assert said(app)[-1] == QUESTION and QUESTION in chat_text(app)
        app._pause()
        await pilot.press("ctrl+q")
    assert read_log(log).complete and replay_log(log).identical


@pytest.mark.parametrize("scenario", sorted(SCENARIOS))
async def test_a_line_right_after_an_answer_and_after_the_episode_ends_reaches_the_chat(tmp_path, scenario):
    # Pilot tests for the phase changes of every scenario (question answered, episode over).
    from coachbot.session.turns import UserTurn

    log = tmp_path / "t.mcap"
    app = CoachApp(open_scenario(scenario, seed=0), log)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause()
        await pilot.press("slash")
        await send(pilot, "why?")
        await send(pilot, QUESTION)  # right after the answer
        await pilot.pause()
        assert app.is_running and isinstance(app.focused, ChatInput)
        assert said(app)[-2:] == ["why?", QUESTION] and QUESTION in chat_text(app)
        for _ in range(400):  # play the episode to its end
            if app.finished:
                break
            app.play_turn(UserTurn.tick())
            await app.turns_settled()
        assert app.finished
        await send(pilot, QUESTION)  # right after the end, wherever the focus is
        await pilot.pause()
        assert app.is_running
        assert said(app)[-1] == QUESTION and chat_text(app).count(QUESTION) == 2
        await pilot.press("ctrl+q")
    assert read_log(log).complete and replay_log(log).identical


@pytest.mark.parametrize("scenario", sorted(SCENARIOS))
async def test_a_line_typed_on_the_map_goes_to_the_chat_in_every_scenario(tmp_path, scenario):
    app = CoachApp(open_scenario(scenario, seed=0), tmp_path / "t.mcap")
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause()
        assert isinstance(app.focused, WorldView)
        await send(pilot, ON_MAP)
        await pilot.pause()
        assert app.is_running and not app.playing
        assert isinstance(app.focused, ChatInput)
        assert said(app) == [ON_MAP]
        assert ON_MAP in chat_text(app)
        await pilot.press("escape")  # back on the map, its keys work again
        assert isinstance(app.focused, WorldView)
        await pilot.press("n")
        assert sum(e.kind == "user_turn" and e.data.get("kind") == "tick" for e in app.runner.events) == 1
        await send(pilot, "q")  # "q" starts a line; the line "q" quits
    assert not app.is_running


async def test_map_keys_work_on_the_map_and_never_inside_a_started_line(tmp_path):
    app = CoachApp(open_scenario("evacuation", seed=0), tmp_path / "t.mcap")
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause()
        await pilot.press("space")  # a map key on the map: autoplay
        assert app.playing
        await pilot.press("space")
        assert not app.playing
        await pilot.press("w", "h", "e", "r", "e", "space", "q")  # a started line takes every key
        assert app.is_running and not app.playing
        assert app.say.value == "where q"
        await pilot.press("enter")
        assert said(app) == ["where q"] and app.say.value == ""


@pytest.mark.parametrize("scenario", ["evacuation", "tabletop", "sudoku", "minesweeper"])
async def test_a_line_whose_first_key_is_q_typed_on_the_map_does_not_quit(tmp_path, scenario):
    app = CoachApp(open_scenario(scenario, seed=0), tmp_path / "t.mcap")
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause()
        assert isinstance(app.focused, WorldView)
        await send(pilot, QUESTION)  # "quick question: ...", straight on the map
        await pilot.pause()
        assert app.is_running
        assert isinstance(app.focused, ChatInput)
        assert said(app) == [QUESTION]
        assert QUESTION in chat_text(app)
        await pilot.press("escape")
        assert isinstance(app.focused, WorldView)
        await send(pilot, "q")  # the line "q" is the parser's quit: the session says goodbye and ends
        await pilot.pause()
    assert not app.is_running
    assert said(app) == [QUESTION, "q"]
    assert read_log(tmp_path / "t.mcap").complete


async def test_a_line_sent_during_a_slow_turn_shows_at_once_and_is_played_after_it(tmp_path):
    app = CoachApp(open_scenario("evacuation", seed=0), tmp_path / "t.mcap")
    app.pilot_waits_for_turns = False
    playing, release = threading.Event(), threading.Event()
    step = app.runner.step

    def held_step(turn):
        if turn.kind == "tick":
            playing.set()
            release.wait(timeout=60)
        return step(turn)

    app.runner.step = held_step
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause()
        await pilot.press("n")
        assert await asyncio.to_thread(playing.wait, 60)
        await send(pilot, "where are you?")
        await pilot.pause()
        assert "you › where are you?" in chat_text(app)  # shown before its turn is played
        assert app.thinking and said(app) == []
        release.set()
        await app.turns_settled()
        await pilot.pause()
        assert said(app) == ["where are you?"]
        assert chat_text(app).count("you › where are you?") == 1  # not shown twice
        assert [e.kind for e in app.events] == [e.kind for e in app.runner.events]


# --------------------------------------------------------------------------- a slow start (item 2)
def slow_maker(scenario: str):
    """A session maker that waits until told: the UI must be up and usable meanwhile."""
    started, go = threading.Event(), threading.Event()

    def make():
        started.set()
        go.wait(timeout=60)
        return open_scenario(scenario, seed=0)

    return make, started, go


async def test_a_slow_session_paints_at_once_and_queues_the_lines_typed_meanwhile(tmp_path):
    from coachbot.tui.lines import line
    from coachbot.tui.world import LoadingView

    log = tmp_path / "t.mcap"
    make, started, go = slow_maker("evacuation")
    app = CoachApp(make, log)
    app.pilot_waits_for_turns = False
    try:
        async with app.run_test(size=SIZE) as pilot:
            await pilot.pause()
            assert await asyncio.to_thread(started.wait, 60)
            assert not app.ready and isinstance(app.world, LoadingView)
            assert line("state_getting_ready") in app.status.parts
            assert line("getting_ready") in " ".join(t.plain for t in app.chat.entries)
            await send(pilot, "where are you?")
            assert "you › where are you?" in chat_text(app)  # shown before the session exists
            go.set()
            await app.turns_settled()
            await pilot.pause()
            assert app.ready and not isinstance(app.world, LoadingView)
            assert said(app) == ["where are you?"]
            assert [e.kind for e in app.events] == [e.kind for e in app.runner.events]
            await pilot.press("ctrl+q")
    finally:
        go.set()
    assert app.return_value == log
    assert read_log(log).complete and replay_log(log).identical


async def test_quitting_while_getting_ready_exits_and_writes_no_log(tmp_path):
    log = tmp_path / "t.mcap"
    make, started, go = slow_maker("evacuation")
    app = CoachApp(make, log)
    app.pilot_waits_for_turns = False
    try:
        async with app.run_test(size=SIZE) as pilot:
            assert await asyncio.to_thread(started.wait, 60)
            await pilot.press("ctrl+q")
            while app.is_running:  # the maker never returns while the app runs: it exits anyway
                await pilot.pause(0.05)
    finally:
        go.set()
    app.turns._thread.join(60)
    assert app.return_value is None and not log.exists()


async def test_a_session_that_cannot_be_made_ends_the_app_with_its_error(tmp_path):
    from coachbot.errors import CoachbotError

    def make():
        raise CoachbotError("the domain is broken")

    app = CoachApp(make, tmp_path / "t.mcap")
    async with app.run_test(size=SIZE) as pilot:
        while app.is_running:
            await pilot.pause(0.05)
    assert app.return_code == 2 and not (tmp_path / "t.mcap").exists()


async def test_a_turn_waiting_for_the_warm_up_says_the_models_are_loading(tmp_path, monkeypatch):
    # The first sudoku move waits seconds for pomegranate; the status bar says why.
    from coachbot.session.turns import UserTurn
    from coachbot.tui import app as app_module
    from coachbot.tui.lines import line

    loading, release = threading.Event(), threading.Event()

    def slow_warm_up(session):
        loading.set()
        release.wait(timeout=60)

    monkeypatch.setattr(app_module, "warm_up", slow_warm_up)
    app = CoachApp(open_scenario("evacuation", seed=0), tmp_path / "t.mcap")
    app.pilot_waits_for_turns = False
    try:
        async with app.run_test(size=SIZE) as pilot:
            await pilot.pause()
            assert await asyncio.to_thread(loading.wait, 60) and app.warming
            app.play_turn(UserTurn.tick())  # queued: the status says so at once, before it is shown
            assert line("state_loading_models") in app.status.parts
            await app.turns_settled()
            release.set()
            while app.warming:  # the warm-up thread posts WarmedUp when it is done
                await pilot.pause(0.01)
            app.play_turn(UserTurn.tick())
            await app.turns_settled()
            assert line("state_loading_models") not in app.status.parts
            await pilot.press("ctrl+q")
    finally:
        release.set()
