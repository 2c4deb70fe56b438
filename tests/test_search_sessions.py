"""The minesweeper and treasure sessions: typed moves, VOI-timed justifications, why, logs, TUI, CLI."""

from __future__ import annotations

import json

import numpy as np
import pytest

from coachbot.cli import main
from coachbot.dialogue.search_moves import Move, parse_move
from coachbot.errors import CoachbotError
from coachbot.registry import open_scenario
from coachbot.session.runner import SessionRunner
from coachbot.session.replay import replay_log
from coachbot.session.turns import UserTurn
from coachbot.tui.search_view import heat_colour, render_search

SIZE = (80, 24)


def lines(events):
    return [e.data["text"] for e in events if e.kind == "coach_utterance"]


@pytest.mark.parametrize("text,move", [
    ("north", Move("move", "north")), ("n", Move("move", "north")), ("go east", Move("move", "east")),
    ("Move West please", Move("move", "west")), ("s", Move("move", "south")), ("dig", Move("goal")),
    ("defuse", Move("goal")), ("follow", Move("follow")), ("why?", None), ("go banana", None), ("", None),
])
def test_move_parser(text, move):
    assert parse_move(text) == move


def test_unknown_condition_is_an_error():
    with pytest.raises(CoachbotError, match="unknown condition"):
        open_scenario("minesweeper", seed=0, condition="vibes")


def test_minesweeper_typed_moves_bumps_and_defuse():
    s = open_scenario("minesweeper", seed=0, condition="arrow")
    start = lines(s.start())
    assert "4 mines" in start[0] and "9x5" in start[0]
    bump = s.step(UserTurn.say("go south"))  # the human starts on the bottom row
    assert "edge of the map" in lines(bump)[0]
    assert not any(e.kind == "world_step" for e in bump) and s.played == 0
    moved = s.step(UserTurn.say("n"))
    step = next(e for e in moved if e.kind == "world_step")
    assert step.data["position"] == [3, 0] and s.played == 1
    assert any(e.kind == "observation" and len(e.data["cells"]) == 3 for e in moved)  # 3 drone squares
    out = lines(s.step(UserTurn.say("defuse")))
    assert out[0] in ("No mine under this one.", "Empty: no mine here.")
    assert "already defused" in lines(s.step(UserTurn.say("defuse")))[0]
    assert "I only know the moves" in lines(s.step(UserTurn.say("go banana")))[0]
    assert "didn't catch" in lines(s.step(UserTurn.say("blorp zzz")))[0]


def _play_to_end(s, limit=200):
    events = list(s.start())
    for _ in range(limit):
        if s.finished:
            break
        events += s.step(UserTurn.tick())
    return events


def test_minesweeper_ends_when_every_mine_is_dealt_with():
    s = open_scenario("minesweeper", seed=0)
    events = _play_to_end(s)
    end = next(e for e in events if e.kind == "episode_end")
    assert end.data["outcome"] == "cleared" and end.data["found"] + end.data["lost"] == 4
    assert "session is over" in lines(s.step(UserTurn.say("north")))[0]


def test_justifications_appear_exactly_when_voi_says_so():
    s = open_scenario("treasure", seed=2)
    events = _play_to_end(s)
    decisions = [e for e in events if e.kind == "decision"]
    assert len(decisions) == 59  # one per game turn after the first suggestion, until the last turn
    for i, e in enumerate(events):
        if e.kind != "decision":
            continue
        n = e.data["numbers"]
        assert e.data["speak"] == (n["V"] - n["C"] > 0) == n["voi"]
        follows = events[i + 1].kind == "justification"
        assert follows == e.data["speak"]
    assert sum(d.data["speak"] for d in decisions) >= 3
    end = next(e for e in events if e.kind == "episode_end")
    assert end.data["outcome"] == "timeout" and end.data["steps"] == 60


def test_why_is_answered_in_plain_words_and_details_from_the_recorded_numbers():
    s = open_scenario("treasure", seed=2)
    s.start()
    for _ in range(30):
        events = s.step(UserTurn.tick())
        d = next((e for e in events if e.kind == "decision"), None)
        if d is not None and d.data["speak"]:
            break
    n = d.data["numbers"]
    answer = " ".join(lines(s.step(UserTurn.say("why?"))))
    assert "V(J)" not in answer and "C(J)" not in answer  # plain by default
    # The kind of explanation in plain words (what it did); its type's name only in the details.
    assert s.templates.fixed(f"kind_{n['kind']}", targets="treasures", target="treasure") in answer
    assert n["kind"].replace("_", " ") not in answer
    details = " ".join(lines(s.step(UserTurn.say("details"))))
    assert f"V(J) = {n['V']:.2f}" in details and f"C(J) = {n['C']:.2f}" in details
    assert n["kind"].replace("_", " ") in details
    for _ in range(30):  # a turn the coach stayed silent: the follow-up gives the numbers that kept it so
        d = next((e for e in s.step(UserTurn.tick()) if e.kind == "decision"), None)
        if d is not None and not d.data["speak"]:
            said = [e.data for e in s.step(UserTurn.say("why?")) if e.kind == "coach_utterance"]
            details = " ".join(lines(s.step(UserTurn.say("how do you know?"))))
            assert said[-1]["template"].startswith("why_not_justified") and "V(J)" not in said[-1]["text"]
            assert f"{d.data['numbers']['V']:.2f}" in details
            break


@pytest.mark.parametrize("condition", ["global_policy", "local_policy", "global_environment", "local_environment"])
def test_each_justification_condition_uses_its_type(condition):
    s = open_scenario("treasure", seed=3, condition=condition)
    events = _play_to_end(s, limit=25)
    kinds = {e.data["kind"] for e in events if e.kind == "justification"}
    assert kinds == {condition}


def test_no_justification_condition_records_voi_but_never_justifies():
    s = open_scenario("treasure", seed=2, condition="none")
    events = _play_to_end(s, limit=30)
    assert not any(e.kind == "justification" for e in events)
    decisions = [e for e in events if e.kind == "decision"]
    assert all(d.data["reason"] == "condition_none" for d in decisions)
    assert any(d.data["numbers"]["voi"] for d in decisions)
    why = " ".join(lines(s.step(UserTurn.say("why?"))))
    assert "never explain" in why and "V(J)" not in why  # plain by default
    details = " ".join(lines(s.step(UserTurn.say("how do you know?"))))
    assert f"V(J) = {decisions[-1].data['numbers']['V']:.2f}" in details


def test_timing_strategies_in_a_session():
    from coachbot.scenarios.search_games.studies import _treasure

    for timing, expected in (("always", 21), ("every", 5)):
        s = _treasure(1, "auto", timing)
        s.start()
        count = 0
        for _ in range(21):
            count += sum(1 for e in s.step(UserTurn.tick()) if e.kind == "justification")
        assert count == expected


@pytest.mark.parametrize("target,condition,turns", [
    ("minesweeper", "heatmap", ["n", "e", "defuse", "why?", "follow", "w"]),
    ("treasure", "global_environment", ["dig", "south", "why?"] + ["tick"] * 8),
])
def test_logs_replay_identically(tmp_path, target, condition, turns):
    log = tmp_path / f"{target}.mcap"
    s = open_scenario(target, seed=4, condition=condition)
    with SessionRunner(s, log) as runner:
        runner.start()
        for t in turns:
            runner.step(UserTurn.tick() if t == "tick" else UserTurn.say(t))
    report = replay_log(log)
    assert report.identical, report.first_difference
    assert report.user_turns == len(turns)


def test_same_seed_same_events():
    a, b = open_scenario("treasure", seed=9), open_scenario("treasure", seed=9)
    ea, eb = _play_to_end(a, 12), _play_to_end(b, 12)
    assert [e.to_json() for e in ea] == [e.to_json() for e in eb]


def test_random_treasure_placement_comes_from_the_seed():
    a, b = open_scenario("treasure:maze_random", seed=1), open_scenario("treasure:maze_random", seed=2)
    assert a.world.targets.sum() == 25 and not np.array_equal(a.world.targets, b.world.targets)


# --------------------------------------------------------------------------- world view
def assert_fits(text, width, height):
    rows = text.split("\n")
    assert len(rows) <= height
    assert all(r.cell_len <= width for r in rows)


def test_heat_colour_is_a_log_scale_from_purple_to_yellow():
    assert heat_colour(0.0) == "rgb(68,1,84)" and heat_colour(1.0) == "rgb(253,231,37)"
    # on a log scale 1% sits two thirds of the way from 0.1% to 100%, far from the purple end
    mid = heat_colour(0.01)
    assert mid != heat_colour(0.001) and mid != heat_colour(0.5)
    assert heat_colour(0.0316) == heat_colour(10 ** -1.5)


@pytest.mark.parametrize("size", [(1, 1), (12, 4), (24, 19), (40, 19), (80, 24)])
@pytest.mark.parametrize("target,condition", [("minesweeper", "combined"), ("minesweeper", "heatmap"),
                                              ("treasure", "global_environment"), ("treasure", "auto")])
def test_render_fits_and_shows_the_human(size, target, condition):
    s = open_scenario(target, seed=2, condition=condition)
    s.start()
    for _ in range(6):
        s.step(UserTurn.tick())
    text = render_search(s.view(), max_width=size[0], max_height=size[1])
    assert_fits(text, *size)
    if size[1] >= 3 and size[0] >= 12:
        assert "@" in text.plain


def test_justification_view_draws_old_path_grey_and_flips_heatmaps():
    s = open_scenario("treasure", seed=2, condition="global_environment")
    s.start()
    for _ in range(40):
        s.step(UserTurn.tick())
        if s.view().justification is not None:
            break
    view = s.view()
    assert view.justification is not None and view.old_pmf is not None
    now = render_search(view, max_width=40, max_height=24, phase=1)
    then = render_search(view, max_width=40, max_height=24, phase=0)
    assert any("grey58" in str(sp.style) for sp in now.spans) or set(view.justification.old_path) <= set(view.path)
    assert "now" in now.plain.split("\n")[0] and "then" in then.plain.split("\n")[0]
    assert [str(sp.style) for sp in now.spans] != [str(sp.style) for sp in then.spans]
    assert "old X" in now.plain


async def test_tui_plays_minesweeper_with_typed_moves(tmp_path):
    from coachbot.session.reader import read_log
    from coachbot.tui.app import CoachApp
    from coachbot.tui.search_view import SearchWorldView

    s = open_scenario("minesweeper", seed=0, condition="combined")
    app = CoachApp(s, tmp_path / "m.mcap")
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause()
        assert isinstance(app.world, SearchWorldView)
        await pilot.press("slash", *"north", "enter")
        await pilot.pause()
        assert s.played == 1
        await pilot.press("escape", "n")  # one suggested step
        await pilot.pause()
        assert s.played == 2
        text = app.world.render()
        assert "@" in text.plain
        assert_fits(text, app.world.size.width, app.world.size.height)
        screen = app.screen.region
        for selector in ("#world", "#chat", "#say", "#status"):
            assert screen.contains_region(app.query_one(selector).region)
        await pilot.press("ctrl+q")
    assert read_log(tmp_path / "m.mcap").complete


# --------------------------------------------------------------------------- CLI
def test_play_headless_json(tmp_path, capsys):
    assert main(["play", "minesweeper", "--headless", "--json", "--condition", "arrow",
                 "--log", str(tmp_path / "p.mcap")]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["scenario"] == "minesweeper" and out["outcome"] == "cleared"


def test_bench_mars_quick_json(capsys):
    assert main(["bench", "mars", "--quick", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["benchmark"] == "mars"
    assert {r["method"] for r in out["rows"]} == {"mars", "hmars"}
    for r in out["rows"]:
        assert {"method", "states", "seconds", "found", "targets"} <= set(r)
        assert r["seconds"] > 0


@pytest.mark.parametrize("argv,first", [
    (["study", "voi-timing", "--participants", "1", "--workers", "1"], "strategy"),
    (["study", "justification", "--participants", "1", "--workers", "2"], "condition"),
    (["study", "hmars", "--participants", "1", "--sessions", "1", "--workers", "1"], "method"),
    (["study", "map-reader", "--participants", "1", "--workers", "1"], "player"),
])
def test_study_json_shapes(argv, first, capsys):
    assert main(argv + ["--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["study"] == argv[1] and out["rows"] and out["notes"]
    assert all(first in r for r in out["rows"])
    if argv[1] == "voi-timing":
        by = {r["strategy"]: r["justifications"] for r in out["rows"]}
        assert by["always"] == 21 and by["every"] == 5 and 0 <= by["voi"] <= 21
    if argv[1] == "justification":
        assert {r["condition"] for r in out["rows"]} >= {"global_policy", "local_policy", "global_environment",
                                                       "local_environment", "none"}
        assert all({"compliance", "compliance_during_justification", "targets_found", "moves"} <= set(r)
                   for r in out["rows"])
    if argv[1] == "hmars":
        assert {r["method"] for r in out["rows"]} == {"hmars", "hmars-no-phase1", "mars", "astar"}
    if argv[1] == "map-reader":  # one seed on each of the 3 fields; following MARS agrees with it every turn
        assert [r["games"] for r in out["rows"]] == [3, 3] and out["rows"][1]["same_as_mars"] == 1.0
        assert 0 < out["rows"][0]["same_as_mars"] < 1


def test_arrow_guidance_still_draws_the_open_field():
    s = open_scenario("minesweeper", seed=0, condition="arrow")
    s.start()
    rows = render_search(s.view(), max_width=30, max_height=20).plain.split("\n")[1:6]
    assert all(len(row[:18].replace(" ", "")) == 9 for row in rows), rows  # every square has a mark


def test_a_policy_justification_says_numbers_that_differ_and_agree_with_the_decision():
    # Seed 1: both paths are capped at the 4 mines there are, so "4.0 against 4.0" would say no
    # difference at all; the line says they tie and gives the decision's D instead.
    s = open_scenario("minesweeper", seed=1)
    events = list(s.start())
    for t in ["north", "go west", "e", "NORTH", "go north 5", "dig"]:
        events += s.step(UserTurn.say(t))
    events += s.step(UserTurn.tick())
    decision = [e for e in events if e.kind == "decision"][-1].data
    j = next(e.data for e in events if e.kind == "justification")
    assert j["kind"] == "global_policy" and f"{j['numbers']['new']:.1f}" == f"{j['numbers']['old']:.1f}"
    line = next(e.data["text"] for e in events if e.kind == "coach_utterance" and "4.0 mines" in e.data["text"])
    assert "against 4.0" not in line and f"{decision['numbers']['D']:.2f}" in line
    why = " ".join(e.data["text"] for e in s.step(UserTurn.say("why?")) if e.kind == "coach_utterance")
    # Plain by default: what the explanation did, not its type's name or D; "details" has those.
    assert "comparing how many mines each path finds overall" in why
    assert "global policy" not in why and "D was" not in why
    details = " ".join(e.data["text"] for e in s.step(UserTurn.say("details")) if e.kind == "coach_utterance")
    assert f"D was {decision['numbers']['D']:.2f}" in details and "global policy" in details


@pytest.mark.parametrize("scenario", ["minesweeper", "treasure"])
def test_the_opening_suggests_no_act_on_a_square_at_only_the_average_chance(scenario):
    # Both games opened with "defuse/dig right here" on a square at the average chance.
    s = open_scenario(scenario, seed=0)
    events = s.start()
    rec = next(e.data for e in events if e.kind == "recommendation")
    open_p = s.world.pmf[s.world.pmf > 0]
    assert rec["goal_prob"] == pytest.approx(open_p.mean(), abs=1e-4)  # every square alike at the start
    said = [e.data for e in events if e.kind == "coach_utterance"]
    guide = said[-1]
    assert guide["template"].startswith("guide_average") and "right here" not in guide["text"]
    assert f"{100 * open_p.mean():.0f}%" in guide["text"] and "stands out" in guide["text"]
    why = lines(s.step(UserTurn.say("why?")))[0]
    assert "no square" in why.lower() and "I suggest you" not in why
    # Once the scans single a square out, the suggestion names it again.
    for _ in range(20):
        events = s.step(UserTurn.tick())
        rec = next((e.data for e in events if e.kind == "recommendation"), None)
        if rec is not None and rec["goal_prob"] > 1.5 * s.world.pmf[s.world.pmf > 0].mean():
            guide = [e.data for e in events if e.kind == "coach_utterance"][-1]
            assert not guide["template"].startswith("guide_average")
            break
    else:
        pytest.fail("no square ever stood out")
