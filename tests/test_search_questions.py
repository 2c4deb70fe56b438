"""The search coach's answers to why not / what if / why didn't you / the policy queries.

The numbers are checked against independent computations on small hand-built maps (paths,
Eq. 5.2-5.5 returns, the chance of setting a mine off) and against the session's own PMF.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from coachbot.cli import main
from coachbot.dialogue.search_moves import parse_situation
from coachbot.explain.voi import VOIParams
from coachbot.registry import open_scenario
from coachbot.search import alternatives as alt
from coachbot.search import policy_questions as pq
from coachbot.search.grid import SearchMap
from coachbot.search.mars import GOAL, FlatMARS, PlannerConfig
from coachbot.search.rewards import HumanParams
from coachbot.search.world import SearchWorld, Sensor
from coachbot.session.turns import UserTurn


def _world(rows: list[str], pmf: dict[tuple[int, int], float], human=(0, 0), mines: bool = True,
           base: float = 0.0) -> SearchWorld:
    passable = np.array([[ch != "#" for ch in r] for r in rows])
    m = SearchMap(passable)
    p = np.full(m.n_states, base)
    for cell, v in pmf.items():
        p[m.state_of(cell)] = v
    return SearchWorld(m, np.zeros(m.n_states, bool), p, m.state_of(human), [m.state_of(human)], Sensor(0.1, 0.1), 2,
                       detonate_on_leave=mines)


def _ask(s, text):
    events = s.step(UserTurn.say(text))
    q = [e for e in events if e.kind == "question"]
    said = [e for e in events if e.kind == "coach_utterance"]
    return (q[0].data if q else None), said


def check_plan_on_pmf(w: SearchWorld, plan: dict, goal: tuple[int, int]) -> None:
    """A logged plan (``Plan.to_data``) starts where the human stands, ends at ``goal`` (0-based)
    with the PMF's chance there, and its risk is that of leaving each square on the way undefused."""
    assert plan["path"][0] == list(w.map.cell_of(w.human)) and plan["goal"] == list(goal)
    assert plan["p_goal"] == pytest.approx(w.pmf[w.map.state_of(goal)], abs=1e-4)
    left = {w.map.state_of(tuple(c)) for c in plan["path"][:-1]}
    assert plan["p_hazard"] == pytest.approx(1 - np.prod([1 - w.pmf[x] for x in left]), abs=1e-4)


# ---------------------------------------------------------------------- the pure layer
def test_plan_numbers_match_a_hand_computation():
    # 1x4 corridor: the human at column 0 (p 0.2), columns 1-3 at 0.1, 0.0, 0.6.
    w = _world(["...."], {(0, 0): 0.2, (0, 1): 0.1, (0, 3): 0.6})
    params = HumanParams(alpha=0.05, beta=10.0, gamma=0.9)
    mdp = alt.human_model(w, params, "defuse")
    plan = alt.to_square(w, mdp, w.map.state_of((0, 3)))
    assert plan.path == (0, 1, 2, 3) and plan.moves == 3 and plan.actions == 4
    assert plan.p_goal == pytest.approx(0.6)
    assert plan.p_hazard == pytest.approx(1 - 0.8 * 0.9 * 1.0)  # leaving columns 0, 1, 2
    assert plan.expected_lost == pytest.approx(0.3)
    assert plan.expected_points(10, -20) == pytest.approx(6 - 6)
    # Eq. 5.3 per move: pmf(s') - penalty - beta pmf(s); Eq. 5.5 at the end, plus the "done" tail.
    penalty, g = 1 - 0.05 * 2, 0.9
    p = [0.2, 0.1, 0.0, 0.6]
    moves = [p[i + 1] - penalty - 10 * p[i] for i in range(3)]
    goal = 10 * 0.6 - penalty + g * (-penalty / (1 - g))
    assert plan.value == pytest.approx(sum(g ** t * r for t, r in enumerate(moves)) + g ** 3 * goal)


def test_treasure_plans_carry_no_hazard_and_take_the_shortest_route():
    w = _world(["...", ".#.", "..."], {(2, 2): 0.5}, mines=False)
    plan = alt.to_square(w, alt.human_model(w, HumanParams()), w.map.state_of((2, 2)))
    assert plan.moves == 4 and plan.p_hazard == 0 and plan.expected_lost == 0


def test_the_careful_route_walks_round_a_likely_mine():
    # Two routes of 2 and 4 moves; the short one leaves a 50% square: 1 + DETOUR * 0.5 > 2 extra moves.
    w = _world(["...", "..."], {(0, 1): 0.5, (0, 2): 0.9})
    plan = alt.to_square(w, alt.human_model(w, HumanParams()), w.map.state_of((0, 2)))
    cells = [w.map.cell_of(s) for s in plan.path]
    assert (0, 1) not in cells and plan.moves == 4 and plan.p_hazard == pytest.approx(0.0)


def test_no_alternative_beats_the_recommendation_in_its_own_mdp():
    w = _world([".....", ".#...", "....."], {(0, 4): 0.7, (2, 0): 0.3, (1, 2): 0.4}, base=0.05)
    cfg = PlannerConfig(human=HumanParams(gamma=0.9), goal_action="defuse", tol=1e-8)
    rec = FlatMARS(cfg).recommend(w)
    mdp = alt.human_model(w, cfg.human, "defuse")
    mine = alt.recommended(w, mdp, rec)
    assert mine.value == pytest.approx(rec.value, abs=1e-6)
    for s in range(w.map.n_states):
        assert alt.to_square(w, mdp, s).value <= mine.value + 1e-6
    for d in ("north", "south", "east", "west"):
        step = alt.step_then(w, mdp, d, rec)
        assert step is None or step.value <= mine.value + 1e-6
    assert alt.step_then(w, mdp, "north", rec) is None  # the top row: blocked
    best = alt.best_in(w, mdp, alt.area_states(w.map, "north_east"))
    assert best.goal in set(alt.area_states(w.map, "north_east").tolist())


def test_areas_partition_the_map_into_halves_and_quarters():
    m = SearchMap(np.ones((5, 9), bool))
    n = m.n_states
    for a, b in (("north_half", "south_half"), ("east_half", "west_half")):
        assert sorted(alt.area_states(m, a).tolist() + alt.area_states(m, b).tolist()) == list(range(n))
    quarters = [alt.area_states(m, q) for q in ("north_east", "north_west", "south_east", "south_west")]
    assert sorted(np.concatenate(quarters).tolist()) == list(range(n))
    with pytest.raises(ValueError, match="unknown area"):
        alt.area_states(m, "attic")


def test_policy_queries_and_the_justification_rule():
    policy = np.array([2, 2, GOAL, 3, 0])
    assert pq.states_taking(policy, GOAL, 4) == ([2], [0, 1, 3])
    w = _world(["...."], {(0, 2): 0.6})
    yes, no = pq.states_aiming(w, policy, [2])
    assert yes == [0, 1, 2, 3] and no == []  # every square's next goal action is at column 2
    rule = pq.justification_rule(VOIParams(alpha=0.5, beta=1.0, gamma=0.3, kappa=0.7, cost=1.5))
    assert (rule["d_alone"], rule["t_alone"]) == (3.0, 1.5)
    assert 0.3 * 1 + 0.7 * rule["t_at_d1"] == pytest.approx(1.5, abs=1e-3)


def test_search_predicates_are_the_pmf_levels_and_places_said_1_based():
    from coachbot.dialogue.templates import load_templates

    w = _world(["....", "...."], {(0, 3): 0.6, (1, 0): 0.25}, base=0.02)
    pset = pq.search_predicates(w, np.zeros(w.map.n_states, bool), [], load_templates("common", "spear", "search"),
                                words={"target": "mine", "goal_past": "defused"})
    j = pset.index("pmf_at_least:30")  # the same squares as 50%, 70%: the first phrasing of a set is kept
    assert pset.predicates[j].phrase == "the squares at 30% or more"
    assert pset.states_of(j).tolist() == [w.map.state_of((0, 3))]
    assert "pmf_at_least:50" not in pset.ids
    assert "the squares north of row 1, column 4" not in [p.phrase for p in pset.predicates]  # nothing is north of row 1
    assert "the squares west of row 1, column 4" in [p.phrase for p in pset.predicates]
    assert any(p.phrase.startswith("the squares ") and " and " in p.phrase for p in pset.predicates if p.parts)


def test_situations_are_parsed_from_what_do_you_do_when_lines():
    assert parse_situation("what do you do when a square is above 50%?") == ("at_least", 0.5)
    assert parse_situation("what do you do if it's under 10 percent") == ("under", 0.1)
    assert parse_situation("what do you do when I'm next to a defused mine") == ("near_found", 0.0)
    assert parse_situation("what do you do on unscanned squares") == ("unscanned", 0.0)
    assert parse_situation("what do you do when it rains") is None


# ---------------------------------------------------------------------- the sessions
def test_why_not_a_square_reports_the_pmf_and_the_risk_it_would_run():
    s = open_scenario("minesweeper", seed=0, condition="arrow")
    s.start()
    for _ in range(5):
        s.step(UserTurn.tick())
    w = s.world
    q, said = _ask(s, "why not go to row 2, column 3?")
    a, r = q["numbers"]["alternative"], q["numbers"]["recommendation"]
    check_plan_on_pmf(w, a, (1, 2))
    assert r["goal"] == list(w.map.cell_of(s.rec.goal))
    assert q["numbers"]["points"]["alternative"] == pytest.approx(10 * a["p_goal"] - 20 * a["expected_lost"], abs=1e-3)
    text = said[0].data["text"]
    assert said[0].data["intent"] == "why_not" and "row 2, column 3" in text
    assert f"{100 * a['p_goal']:.0f}% chance of a mine" in text and f"{100 * r['p_goal']:.0f}% chance" in text


def test_what_if_the_first_suggested_move_is_the_suggestion_itself():
    s = open_scenario("minesweeper", seed=0, condition="combined")
    s.start()
    for _ in range(5):
        s.step(UserTurn.tick())
    first = s.rec.next_action
    q, said = _ask(s, f"what if I go {first}?")
    assert q["numbers"]["same"] is True and said[0].data["template"].startswith("what_if_mine")


def test_unknown_impossible_and_blocked_alternatives_get_a_clear_reply():
    s = open_scenario("treasure", seed=3)
    s.start()
    for text, key in (("why not the banana stand?", "alt_unknown"), ("why not row 40, column 2?", "alt_off_map"),
                      ("what if I go to row 2, column 2?", "alt_wall"), ("what do you do when it rains?", "wdydw_what"),
                      ("when do you?", "when_what")):
        q, said = _ask(s, text)
        assert q is None and said[0].data["template"].startswith(key), (text, said[0].data)
    s.step(UserTurn.say("dig"))
    _, said = _ask(s, "what if I dig here?")
    assert said[0].data["template"].startswith("alt_settled")


def test_when_do_you_counts_the_policy_and_the_cover_claims_what_it_says():
    s = open_scenario("minesweeper", seed=2, condition="combined")
    s.start()
    for _ in range(12):
        s.step(UserTurn.tick())
    q, said = _ask(s, "when do you tell me to defuse?")
    n = q["numbers"]
    policy = s.rec.policy[:s.world.map.n_states]
    goal_squares = int((policy == GOAL).sum())
    described = n["others"] if n["complement"] else n["targets"]
    assert described == goal_squares and n["targets"] + n["others"] == s.world.map.n_states
    assert f"{goal_squares} of" in said[0].data["text"] and said[0].data["intent"] == "when_do_you"
    q, said = _ask(s, "when do you explain?")
    assert q["numbers"]["decisions"] == s.decision_count and "D above 3" in said[0].data["text"]


def test_what_do_you_do_from_a_square_is_the_policy_rollout():
    s = open_scenario("minesweeper", seed=2, condition="combined")
    s.start()
    q, said = _ask(s, "what do you do when I'm at row 3, column 3?")
    assert q["numbers"]["square"] == [2, 2] and q["numbers"]["plan"]["path"][0] == [2, 2]
    assert said[0].data["text"].startswith(("From row 3, column 3", "If you were at row 3, column 3"))


def test_why_didnt_you_explains_the_silence_from_the_decision():
    s = open_scenario("minesweeper", seed=0)
    s.start()
    _, said = _ask(s, "why didn't you justify that?")
    assert said[0].data["template"].startswith("why_start")
    s.step(UserTurn.tick())
    decision = s.assessment
    _, said = _ask(s, "why didn't you explain?")
    assert said[0].data["intent"] == "why_didnt_you"
    assert "V(J)" not in said[0].data["text"]  # plain words by default
    _, said = _ask(s, "how do you know?")  # the numbers on request
    assert said[0].data["intent"] == "details"
    assert f"V(J) = {decision.v:.2f}" in said[0].data["text"] and f"C(J) = {decision.cost:.2f}" in said[0].data["text"]


def test_the_coach_asks_before_you_leave_a_likely_mine():
    s = open_scenario("minesweeper", seed=0, condition="arrow")
    s.start()
    s.world.pmf[s.world.human] = 0.6
    here = s.world.human
    q, said = _ask(s, "north")
    assert q["intent"] == "confirm_leave" and "(yes/no)" in said[0].data["text"] and s.world.human == here
    _, said = _ask(s, "no")
    assert said[0].data["template"].startswith("confirm_stay") and s.world.human == here
    _ask(s, "north")
    s.step(UserTurn.say("yes"))
    assert s.world.human != here and s.played == 1
    _, said = _ask(s, "yes")
    assert said[0].data["template"].startswith("yes_no_nothing")
    s.world.pmf[s.world.human] = 0.6
    here = s.world.human
    _ask(s, "south")
    s.step(UserTurn.say("s"))  # the same move again counts as yes
    assert s.world.human != here and s.played == 2


def test_sessions_with_questions_are_deterministic():
    turns = [UserTurn.tick(), UserTurn.say("why not go to row 2, column 3?"), UserTurn.tick(),
             UserTurn.say("when do you go north?"), UserTurn.say("what if I search the north-east?"),
             UserTurn.say("what do you do when a square is above 10%?")]

    def run():
        s = open_scenario("minesweeper", seed=4, condition="combined")
        out = [e.to_json() for e in s.start()]
        for t in turns:
            out += [e.to_json() for e in s.step(t)]
        return out

    assert run() == run()


def test_cli_parse_grounds_search_slots(capsys):
    assert main(["parse", "why not go to row 2, column 3?", "--scenario", "minesweeper", "--json"]) == 0
    assert json.loads(capsys.readouterr().out) == {"intent": "why_not", "slots": {"cell": "2,3"}}
    assert main(["parse", "what happens if I search the north-east?", "--scenario", "treasure", "--json"]) == 0
    assert json.loads(capsys.readouterr().out) == {"intent": "what_if", "slots": {"region": "north_east"}}
    assert main(["parse", "when do you tell me to dig?", "--scenario", "treasure", "--json"]) == 0
    assert json.loads(capsys.readouterr().out) == {"intent": "when_do_you", "slots": {"action": "dig"}}


@pytest.mark.parametrize("scenario,goal", [("minesweeper", "defuse"), ("treasure", "dig")])
def test_f1_help_and_the_help_line_list_the_search_questions(scenario, goal):
    from coachbot.tui.help_screen import help_lines

    keys = {"inspector": "f2", "theme": "f3", "palette": "ctrl+p", "help": "f1"}
    text = " ".join(help_lines(open_scenario(scenario, seed=0), keys))
    assert f"when do you tell me to {goal}?" in text and "what if I search the north-east?" in text
    s = open_scenario(scenario, seed=0)
    s.start()
    _, said = _ask(s, "help")
    square = s.example_square()
    assert s.world.map.passable[square["row"] - 1, square["col"] - 1]  # the example names a real square
    assert f"why not go to row {square['row']}, column {square['col']}?" in said[0].data["text"]


def test_a_question_in_between_keeps_the_yes_no_question_open():
    s = open_scenario("minesweeper", seed=0, condition="arrow")
    s.start()
    s.world.pmf[s.world.human] = 0.6
    here = s.world.human
    _ask(s, "north")
    s.step(UserTurn.say("why?"))
    s.step(UserTurn.say("where are you?"))
    s.step(UserTurn.say("yes"))
    assert s.world.human != here and s.played == 1


# ---------------------------------------------------------------------- words agree with the numbers shown
def test_risks_that_read_the_same_get_more_decimals_before_one_is_called_riskier():
    from coachbot.scenarios.search_games.questions import risk_shown

    assert risk_shown(0.0062, 0.0051) == ("0.6", "0.5")  # both "1%" in whole percents
    assert risk_shown(0.3, 0.1) == ("30", "10")
    assert risk_shown(0.01, 0.01) == ("1", "1")


def test_why_not_west_never_calls_a_route_riskier_when_both_risks_read_the_same():
    # Seed 0 after 9 moves, "why not go west?" said "riskier" with 1% beside both.
    import re

    s = open_scenario("minesweeper", seed=0)
    s.start()
    checked = 0
    for _ in range(14):
        if s.finished:
            break
        for q in ("why not go west?", "why not go east?", "why not go north?", "why not go south?"):
            question, said = _ask(s, q)
            text = said[0].data["text"]
            risks = re.findall(r"with a (\S+)% risk", text)
            if len(risks) == 2 and question is not None:
                n = question["numbers"]
                alt_risk, rec_risk = n["alternative"]["p_hazard"], n["recommendation"]["p_hazard"]
                if "riskier" in text or "safer" in text:
                    checked += 1
                    assert risks[0] != risks[1], text  # the words and the numbers agree
                    assert ("riskier" in text) == (alt_risk > rec_risk) or "safer" in text
        s.step(UserTurn.tick())
    assert checked  # the contrast was drawn at least once
