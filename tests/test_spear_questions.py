"""The SPEAR study coaches answer why not / what if / the Hayes-Shah queries with numbers.

The worlds here are small enough to work the answers out by hand; each test says how.
"""

import json

import numpy as np
import pytest

from coachbot.cli import main
from coachbot.explain import policy_queries as pq
from coachbot.planning import grid_mdp, value_iteration
from coachbot.scenarios.reward_tasks.cleaning import CleaningSession
from coachbot.scenarios.reward_tasks.navigation import NavigationSession
from coachbot.session.turns import UserTurn
from coachbot.sim.cleaning import parse_cleaning
from coachbot.sim.navigation import parse_navigation

# S at (1, 1), one red cell at (1, 3) costing 25, G at (1, 5); row 2 is open. Straight east is
# 4 steps through the red cell: -1 -26 -1 +99 = 71. Round it by row 2 is 6 steps: -6 + 100 = 94.
LINE = """
[scenario]
id = "navigation"
name = "Line"

[map]
terrain = \"\"\"
#######
#S.r.G#
#.....#
#######
\"\"\"

[colours.r]
name = "red"
reward = -25.0

[coach]
threshold = -20.0
updates = ["negative"]

[agent]
told_bad = -25.0
"""

# Three objects: a wrapper (trash, +10), a full cereal box (not trash, -50), a can (trash, +10).
TABLE = """
[scenario]
id = "cleaning"
name = "Three"

[types.wrapper]
plural = "wrappers"

[types.cereal]
plural = "cereals"

[types.can]
plural = "cans"

[[object]]
id = "wrapper"
phrase = "the wrapper"
type = "wrapper"
colour = "orange"

[[object]]
id = "cereal"
phrase = "the cereal"
type = "cereal"
colour = "red"
trash = false

[[object]]
id = "can"
phrase = "the can"
type = "can"
colour = "silver"

[rewards]
trash = 10.0
keep = -50.0

[coach]
threshold = -30.0
updates = ["negative"]
"""


def _session(cls, parse, text, **kw):
    s = cls(parse(text, "<test>"), seed=0, **kw)
    s.start()
    return s


def _ask(s, text):
    """The question event's numbers (None if none) and the coach's reply to ``text``."""
    events = s.step(UserTurn.say(text))
    q = next((e.data for e in events if e.kind == "question"), None)
    said = [e.data for e in events if e.kind == "coach_utterance"]
    assert len(said) == 1
    return q, said[0]


@pytest.fixture
def line():
    return _session(NavigationSession, parse_navigation, LINE)


def test_the_coach_warned_of_the_red_cell_first(line):
    assert line.last_update is not None and line.last_update.update.dnf == "the red cells"


def test_why_not_the_red_cells_rolls_the_straight_route_out_against_the_best(line):
    q, said = _ask(line, "why not go to the red cells?")
    alt, rec = q["numbers"]["alternative"], q["numbers"]["recommendation"]
    # Straight into (1, 3) takes 2 steps (-1, -26), then the best way on to G 2 more (-1, +99).
    assert (alt["expected_return"], alt["steps"], alt["p_bad"], alt["bad_entered"]) == (71.0, 4.0, 1.0, 1.0)
    assert (rec["expected_return"], rec["steps"], rec["p_bad"]) == (94.0, 6.0, 0.0)
    assert said["intent"] == "why_not" and said["template"].startswith("why_not_worse")
    assert "scores 71" in said["text"] and "scores 94" in said["text"] and "crossing 1 red cell" in said["text"]


def test_what_if_a_step_into_the_wall_costs_one_step(line):
    q, said = _ask(line, "what happens if I go up?")
    alt, rec = q["numbers"]["alternative"], q["numbers"]["recommendation"]
    assert q["slots"] == {"direction": "north"}
    # North of S is wall: the agent stays put (-1), then takes the best way (94 in 6).
    assert (alt["expected_return"], alt["steps"]) == (rec["expected_return"] - 1, rec["steps"] + 1)
    assert said["intent"] == "what_if"


def test_when_do_you_go_east_is_described_by_spear_ip_over_the_agents_policy(line):
    q, said = _ask(line, "when do you go east?")
    policy = line.world.policy(line.estimate)
    live = [s for s in range(line.world.mdp.n_states) if not line.world.mdp.terminal[s]]
    east = [s for s in live if line.world.mdp.action_names[policy[s]] == "east"]
    n = q["numbers"]
    assert (n["yes"], n["no"]) == (len(east), len(live) - len(east))
    assert n["understatement"] == 0  # the cover takes in every cell where it goes east
    assert f"{len(east)} of the {len(live)} cells" in said["text"] or f"{len(east)} of {len(live)}" in said["text"]


def test_what_do_you_do_next_to_the_red_cell_lists_the_actions_there(line):
    q, said = _ask(line, "what do you do when you are next to a red cell?")
    assert q["slots"] == {"region": "next_to_red"}
    policy = line.world.policy(line.estimate)
    names = line.world.mdp.action_names
    near = [(1, 2), (1, 4), (2, 3)]
    expect = {}
    for c in near:
        expect[names[policy[line.world.state(c)]]] = expect.get(names[policy[line.world.state(c)]], 0) + 1
    assert q["numbers"]["actions"] == expect
    assert said["intent"] == "what_do_you_do_when"


def test_an_unknown_alternative_gets_a_clear_reply_naming_what_it_knows(line):
    q, said = _ask(line, "why not the zebra crossing?")
    assert q is None
    assert said["template"].startswith("alt_unknown") and "the red cells" in said["text"]


def test_why_didnt_you_after_a_warning_says_what_was_said(line):
    _q, said = _ask(line, "why didn't you say anything?")
    assert said["template"].startswith("why_didnt_warned") and "the red cells" in said["text"]


def test_a_silence_in_the_control_condition_gives_nothing_away():
    s = _session(NavigationSession, parse_navigation, LINE, condition="silent")
    _, said = _ask(s, "why didn't you say anything?")
    n = s.decision.numbers  # the withheld update is in the log, not in the answer
    assert said["template"].startswith("why_observing")
    # The route straight east: -1 then -26, so it falls to -20 at step 2, and scores 71 over 4 steps.
    assert (s.decision.reason, n["plan_return"], n["crossing_step"], n["threshold"]) == ("condition_silent", 71.0, 2, -20.0)
    assert "71" not in said["text"] and "-20" not in said["text"]


def test_answers_are_deterministic_and_asking_never_changes_the_episode():
    slip = LINE.replace("[coach]", "[dynamics]\nslip = 0.2\n\n[coach]")
    turns = ["why not go to the red cells?", "what if I go down?", "when do you go east?"]

    def run(ask):
        s = _session(NavigationSession, parse_navigation, slip)
        out = []
        for t in (turns if ask else []):
            out += s.step(UserTurn.say(t))
        for _ in range(8):
            out += s.step(UserTurn.tick())
        return out

    a, b, quiet = run(True), run(True), run(False)
    assert [e.to_json() for e in a] == [e.to_json() for e in b]
    q = next(e for e in a if e.kind == "question")
    assert q.data["numbers"]["alternative"]["samples"] == pq.ROLLOUTS
    steps = [e.data for e in a if e.kind == "world_step"]
    assert steps == [e.data for e in quiet if e.kind == "world_step"]


# ---------------------------------------------------------------------- cleaning
@pytest.fixture
def table():
    return _session(CleaningSession, parse_cleaning, TABLE)


def test_why_not_throw_away_the_cereal_costs_its_value(table):
    q, said = _ask(table, "why not throw away the cereal?")
    alt, rec = q["numbers"]["alternative"], q["numbers"]["recommendation"]
    assert q["slots"]["action"] == "throw away"
    assert (alt["expected_return"], alt["p_bad"]) == (10 - 50 + 10, 1.0)  # wrapper, cereal, can all binned
    assert (rec["expected_return"], rec["p_bad"]) == (20.0, 0.0)  # the cereal left on the table
    assert "-30" in said["text"] and "the cereal, which isn't trash" in said["text"]


def test_an_object_named_alone_is_the_other_choice_from_the_recommendation(table):
    q, _ = _ask(table, "what if you do something else with the can?")
    assert q["numbers"]["alternative"]["expected_return"] == 10.0  # the can left: only the wrapper binned


def test_when_do_you_throw_things_away_names_the_trash(table):
    q, said = _ask(table, "when do you throw things away?")
    n = q["numbers"]
    # After "don't throw away the cereal" the robot bins the wrapper and the can: 2 of 3. The
    # smaller side is described: everything but the cereal.
    assert (n["yes"], n["no"], n["complement"]) == (2, 1, True)
    assert "everything" in said["text"] and "the cereal" in said["text"] and "2 of" in said["text"]


def test_what_do_you_do_with_the_cereal(table):
    q, said = _ask(table, "what do you do with the cereal?")
    assert q["numbers"]["actions"] == {"leave": 1}
    assert "leave the cereal" in said["text"]


# ---------------------------------------------------------------------- the shared pieces
def test_parse_grounds_the_scenarios_names(capsys):
    assert main(["parse", "what do you do when you are next to a red cell?", "--scenario", "navigation",
                 "--json"]) == 0
    assert json.loads(capsys.readouterr().out) == {"intent": "what_do_you_do_when",
                                                   "slots": {"region": "next_to_red"}}
    assert main(["parse", "what if I pick up the cereal first?", "--scenario", "cleaning:cereals", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["slots"] == {"action": "throw away", "object": "type:cereal"}
    assert main(["parse", "why not take the north stairs?", "--scenario", "fire-rescue", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["slots"] == {"alternative": "rooms:north_stairs", "kind": "region"}


def test_simulate_samples_with_the_generator_it_is_given():
    enter = np.array([[0.0, -10.0, 0.0, 100.0]])
    end = np.array([[False, False, False, True]])
    mdp = grid_mdp(np.ones((1, 4), bool), enter_reward=enter, terminal=end, step_reward=-1.0, slip=0.3).mdp
    best = [pq.Phase(value_iteration(mdp).policy)]
    a = pq.simulate(mdp, best, 0, bad=enter.ravel() < 0, rng=np.random.default_rng(3), k=50)
    b = pq.simulate(mdp, best, 0, bad=enter.ravel() < 0, rng=np.random.default_rng(3), k=50)
    assert a == b and a.samples == 50
    assert a.p_bad == 1.0  # the only way to the goal is through the bad cell
    assert a.steps >= 3 and a.expected_return <= 87.0
