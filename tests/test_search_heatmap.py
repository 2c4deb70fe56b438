"""Minesweeper's heatmap condition: the human sees the map and no suggestion, so the coach never
speaks of one, a tick walks as a map reader would, and questions are answered from the map."""

from __future__ import annotations

import re

import numpy as np
import pytest

from coachbot.registry import open_scenario
from coachbot.search import alternatives as alt
from coachbot.search.grid import MOVE_NAMES, SearchMap
from coachbot.search.rewards import HumanParams
from coachbot.search.world import SearchWorld, Sensor
from coachbot.scenarios.search_games.minesweeper import MAP_CHANGE
from coachbot.scenarios.search_games.map_questions import _map_key
from coachbot.session.turns import UserTurn
from coachbot.tui.inspector import inspector_lines
from test_search_questions import _ask, check_plan_on_pmf

#: Words that speak of a suggestion, a plan of the coach's or a change of one ("I don't suggest
#: moves in this condition", "no suggestions" say there is none, and pass).
SUGGESTION = re.compile(r"(?<!don't )(?<!no )suggest|\bmine:|\bmy (plan|advice|path)\b|changed my|new (plan|path)|old (one|path)|"
                        r"\bI'd (tell|send)\b|\bI rate\b", re.IGNORECASE)

QUESTIONS = [
    "why?", "why not dig at row 3, column 5?", "why not defuse at row 1, column 9?", "what if I go to row 2, column 2?",
    "why didn't you tell me to go right?", "why not go north?", "what if I go east?", "what if I search the north-east?",
    "why not search the south-west?", "what about the mine?", "why not defuse here?", "when do you go north?",
    "when do you tell me to defuse?", "when do you send me to the north-east?", "when do you send me to row 1, column 1?",
    "when do you send me to the mine?", "what do you do when I'm at row 3, column 3?",
    "what do you do when I'm on an unscanned square?", "what do you do when a square is above 50%?",
    "what do you do in the north-east?", "what do you do on squares already defused?", "when do you explain?",
    "why didn't you explain?", "why not the bananas?", "help", "flurb north",
]


def _lines(events) -> list[str]:
    return [e.data["text"] for e in events if e.kind == "coach_utterance"]


def _session_lines(condition: str, seed: int = 2, ticks: int = 16) -> tuple[list[str], list]:
    s = open_scenario("minesweeper:field_c", seed=seed, condition=condition)
    events = list(s.start())
    for t in QUESTIONS[:6]:
        events += s.step(UserTurn.say(t))
    for _ in range(ticks):
        events += s.step(UserTurn.tick())
    for t in QUESTIONS:
        events += s.step(UserTurn.say(t))
    return _lines(events), events


def test_heatmap_answers_never_speak_of_a_suggestion():
    lines, events = _session_lines("heatmap")
    assert len(lines) > len(QUESTIONS)
    bad = [x for x in lines if SUGGESTION.search(x)]
    assert not bad, bad
    # Nothing shown, so nothing justified; value of information is still computed and logged.
    assert not any(e.kind == "justification" for e in events)
    decisions = [e for e in events if e.kind == "decision"]
    assert decisions and all(not d.data["speak"] and d.data["reason"] == "condition_map_only" for d in decisions)


def test_the_same_questions_speak_of_the_suggestion_where_one_is_shown():
    # The wording check above is not vacuous: with the suggestion on screen the answers use it.
    lines, _ = _session_lines("combined")
    assert sum(bool(SUGGESTION.search(x)) for x in lines) >= 5


def test_a_heatmap_tick_follows_the_map_not_the_hidden_recommendation():
    s = open_scenario("minesweeper:field_a", seed=0, condition="heatmap")
    s.start()
    w = s.world
    differs = 0
    for _ in range(40):
        if s.finished:
            break
        here, pmf = w.human, w.pmf.copy()
        dist, _ = alt.routes(w, here)
        hottest = alt.likeliest(w)
        recommended = s.rec.next_action
        action = next(e.data["action"] for e in s.step(UserTurn.tick()) if e.kind == "world_step")
        differs += action != recommended
        if pmf[here] >= s.hot_level:
            assert action == "defuse"  # a likely square is defused before it is left
        elif action == "defuse":
            assert here == hottest
        else:
            # the step starts a cheapest careful route to the hottest square
            nxt = int(w.map.succ[MOVE_NAMES.index(action), here])
            before = SearchWorld(w.map, w.targets, pmf, nxt, [], w.sensor, w.n_targets, detonate_on_leave=True)
            from_next, _ = alt.routes(before, nxt)
            step_cost = 1 + alt.DETOUR * pmf[here]
            assert from_next[hottest] + step_cost == pytest.approx(dist[hottest])
    assert differs > 0  # it does not follow the suggestion the human cannot see


def test_other_conditions_still_follow_the_suggestion():
    s = open_scenario("minesweeper:field_c", seed=2, condition="arrow")
    s.start()
    for _ in range(15):
        recommended = s.rec.next_action
        action = next(e.data["action"] for e in s.step(UserTurn.tick()) if e.kind == "world_step")
        assert action == recommended


def _map_line(lines: list[str]) -> str | None:
    return next((x for x in lines if "or more:" in x or "or more)" in x), None)


def test_the_map_line_names_the_square_a_tick_heads_for_when_the_map_changed():
    s = open_scenario("minesweeper:field_c", seed=2, condition="heatmap")
    line = _map_line(_lines(s.start()))
    said = silent = 0
    for _ in range(20):
        if line is not None:
            said += 1
            r, c = (int(v) for v in re.search(r"row (\d+), column (\d+)", line).groups())
            named, p_named = s.world.map.state_of((r - 1, c - 1)), float(s.world.pmf[s.world.map.state_of((r - 1, c - 1))])
            assert named == alt.likeliest(s.world)  # the square the map reader heads for
        else:  # not said again: the same hottest square, its chance within MAP_CHANGE of what was said
            silent += 1
            assert alt.likeliest(s.world) == named and abs(s.world.pmf[named] - p_named) < MAP_CHANGE
        here, hot_here = s.world.human, s.world.pmf[s.world.human] >= s.hot_level
        events = s.step(UserTurn.tick())
        action = next(e.data["action"] for e in events if e.kind == "world_step")
        assert (action == "defuse") == (named == here or hot_here)
        line = _map_line(_lines(events))
    assert said > 3 and silent > 0


def test_why_not_a_square_compares_it_with_the_hottest_square():
    s = _after_ticks()
    w = s.world
    hottest = alt.likeliest(w)
    q, said = _ask(s, "why not dig at row 3, column 4?")
    text = said[0].data["text"]
    check_plan_on_pmf(w, q["numbers"]["alternative"], (2, 3))
    check_plan_on_pmf(w, q["numbers"]["hottest"], w.map.cell_of(hottest))
    assert "recommendation" not in q["numbers"]
    p_alt, p_hot = float(w.pmf[w.map.state_of((2, 3))]), float(w.pmf[hottest])
    assert p_alt < p_hot and q["numbers"]["contrast"].startswith("map_colder")
    assert f"({100 * p_hot:.0f}% chance" in text and "row 3, column 4" in text


def test_help_in_the_heatmap_condition_describes_the_map_step():
    s = open_scenario("minesweeper:field_c", seed=2, condition="heatmap")
    s.start()
    text = _lines(s.step(UserTurn.say("help")))[0]
    assert "hottest one" in text and "suggest" not in text
    # a tick may defuse instead of stepping, so neither help nor the unknown-move line promises a step
    unknown = {_lines(s.step(UserTurn.say("go norht" if i % 2 else "walk banana")))[0] for i in range(8)}
    assert len(unknown) >= 2 and "one step toward" not in text
    assert all("one step toward" not in x and ("defuse a likely" in x or "a defuse if" in x) for x in unknown)


# ---------------------------------------------------------------------- the pure layer
def _world(pmf: list[float], human: int = 0) -> SearchWorld:
    m = SearchMap(np.ones((1, len(pmf)), bool))
    return SearchWorld(m, np.zeros(len(pmf), bool), np.array(pmf), human, [human], Sensor(0.1, 0.1), 1,
                       detonate_on_leave=True)


def test_likeliest_breaks_ties_by_the_nearest_and_keeps_to_a_set():
    w = _world([0.1, 0.4, 0.0, 0.4, 0.2], human=4)
    assert alt.likeliest(w) == 3 and alt.likeliest(w, start=0) == 1
    assert alt.likeliest(w, states=[0, 2, 4]) == 4 and alt.likeliest(w, states=[2]) is None
    assert alt.tied_with(w, 3) == 2 and alt.tied_with(w, 4) == 1


def test_map_step_defuses_a_likely_square_then_heads_for_the_hottest():
    mdp = lambda w: alt.human_model(w, HumanParams(), "defuse")
    w = _world([0.2, 0.1, 0.9])
    assert alt.map_step(w, mdp(w), "defuse", 0.3) == "east"
    assert alt.map_step(w, mdp(w), "defuse", 0.2) == "defuse"
    w = _world([0.0, 0.0, 0.0])
    assert alt.map_step(w, mdp(w), "defuse", 0.3) is None
    w = _world([0.0, 0.5, 0.9], human=1)
    plan = alt.step_to(w, mdp(w), "west", 2)
    assert plan.path == (1, 0, 1, 2) and plan.goal == 2 and alt.next_action(w, plan, "defuse") == "west"
    assert alt.to_likeliest(w, mdp(w)).path == (1, 2)


def test_ties_are_relative_counted_over_reachable_squares_and_over_a_set():
    w = _world([0.4, 0.4, 0.0, 0.4 + 1e-12, 2e-6, 1e-6, 1e-6], human=0)
    assert alt.tied_with(w, 0) == 3 and alt.tied_with(w, 0, states=[1, 4, 5]) == 1
    # near-zero squares of different chance are not lumped together (no absolute tolerance)
    assert alt.tied_with(w, 4) == 1 and alt.tied_with(w, 5) == 2
    walled = SearchMap(np.array([[True, True, False, True]]))
    w = SearchWorld(walled, np.zeros(3, bool), np.array([0.1, 0.4, 0.4]), 0, [0], Sensor(0.1, 0.1), 1,
                    detonate_on_leave=True)
    assert alt.tied_with(w, 1) == 1  # the square behind the wall cannot be reached, so it ties with nothing
    assert alt.likeliest(w, states=[2]) is None


def test_a_walled_off_open_square_is_not_called_settled():
    from coachbot.scenarios.search_games.map_questions import nothing_open_key
    walled = SearchMap(np.array([[True, False, True]]))
    w = SearchWorld(walled, np.zeros(2, bool), np.array([0.0, 0.5]), 0, [0], Sensor(0.1, 0.1), 1, detonate_on_leave=True)
    assert alt.map_step(w, alt.human_model(w, HumanParams(), "defuse"), "defuse", 0.3) is None
    assert nothing_open_key(w) == "map_nothing_reachable"
    w.pmf[:] = 0.0
    assert nothing_open_key(w) == "map_nothing_open"


def _plan(path, goal, p_goal=0.5, p_hazard=0.0) -> alt.Plan:
    return alt.Plan(tuple(path), goal, p_goal, p_hazard, p_hazard, 0.0)


def test_a_way_to_the_hottest_square_is_a_detour_only_when_longer():
    hot = _plan((0, 1, 2), 2, p_hazard=0.1)
    assert _map_key(_plan((0, 1, 2), 2, p_hazard=0.1), hot, 10, -20)[0] == "map_hottest"
    assert _map_key(_plan((0, 3, 4, 2), 2, p_hazard=0.0), hot, 10, -20)[0] == "map_detour"
    assert _map_key(_plan((0, 5, 2), 2, p_hazard=0.3), hot, 10, -20)[0] == "map_riskier"  # as long, riskier
    assert _map_key(_plan((0, 2), 2, p_hazard=0.4), hot, 10, -20)[0] == "map_shortcut"
    assert _map_key(_plan((0, 6), 6, p_goal=0.5 + 1e-13), hot, 10, -20)[0] == "map_as_hot"
    assert _map_key(_plan((0, 6), 6, p_goal=0.2), hot, 10, -20)[0].startswith("map_colder")


def _after_ticks(condition="heatmap", ticks=16):
    s = open_scenario("minesweeper:field_c", seed=2, condition=condition)
    s.start()
    for _ in range(ticks):
        s.step(UserTurn.tick())
    return s


def test_why_didnt_you_always_says_there_is_no_advice_here():
    s = _after_ticks()
    texts = set()
    for t in ["why didn't you tell me to go right?", "why didn't you send me to row 1, column 9?",
              "why didn't you tell me to go north?", "why didn't you send me to the mine?"] * 2:
        q, said = _ask(s, t)
        texts.add(said[0].data["text"])
        assert "no advice in this condition" in said[0].data["text"], said[0].data["text"]
    assert len(texts) >= 4 and all("no advice in this condition" in v for v in s.templates.variants["map_why_didnt_alt"])


def test_the_mine_is_the_hottest_square_said_without_going_round_in_a_circle():
    s = _after_ticks()
    for t in ("what about the mine?", "why not the mine?"):
        q, said = _ask(s, t)
        text = said[0].data["text"]
        assert q["numbers"]["contrast"] == "map_likeliest" and "way to its hottest" not in text
        assert re.search(r"hottest, row \d+, column \d+ at \d+%", text) or "hottest square, row" in text


def test_the_view_and_the_inspector_keep_the_hidden_suggestion_off_the_screen():
    s = _after_ticks(ticks=3)
    v = s.view()
    assert v.path == () and v.goal is None and s.rec is not None and s.rec.path  # planned, not shown
    log = []
    s2 = open_scenario("minesweeper:field_c", seed=2, condition="heatmap")
    log += s2.start()
    log += s2.step(UserTurn.tick())
    recs = [e for e in log if e.kind == "recommendation"]
    assert recs and all(e.data["shown"] is False and e.data["path"] for e in recs)  # the log keeps it
    shown = "\n".join(t.plain for t in inspector_lines(log))
    assert "recommendation" not in shown and "goal_prob" not in shown
    log = []
    s3 = open_scenario("minesweeper:field_c", seed=2, condition="combined")
    log += s3.start()
    log += s3.step(UserTurn.tick())
    assert "goal_prob" in "\n".join(t.plain for t in inspector_lines(log))
    assert s3.view().path


def test_the_threshold_is_worded_the_same_everywhere():
    s = _after_ticks(ticks=6)
    lines, _ = _session_lines("heatmap", ticks=8)
    level = [x for x in lines if "30%" in x]
    assert level and all("30% or more" in x for x in level), level
    assert not any("above 30" in x for x in lines)
    assert s.hot_level == 0.3


def test_an_arrow_why_gives_the_chance_as_the_coachs_own_reason():
    s = open_scenario("minesweeper:field_c", seed=2, condition="arrow")
    s.start()
    texts = {_ask(s, "why?")[1][0].data["text"] for _ in range(6)}
    assert all("%" not in x or "not shown" in x or "don't see" in x for x in texts), texts
    s = open_scenario("minesweeper:field_c", seed=2, condition="combined")
    s.start()
    assert "%" in _ask(s, "why?")[1][0].data["text"]  # at the start: every square at the same chance
    while s.rec.goal is None or s.no_better_than_average(s.rec):  # until a square stands out
        s.step(UserTurn.tick())
    assert "the chance of a mine there is" in _ask(s, "why?")[1][0].data["text"]
