"""Contrastive and policy questions in the RARE scenarios (two-rewards, sudoku), checked against
independent computations: shortest paths on the grid, brute-force completion counts on the board."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from coachbot.dialogue.intents import Parser
from coachbot.dialogue.vocabulary import load_vocabulary
from coachbot.paths import domains_dir
from coachbot.registry import open_scenario
from coachbot.session.turns import UserTurn
from coachbot.sim.gridworld.domain import load_two_rewards
from coachbot.sim.gridworld.questions import (
    optimal_policy,
    simulate,
    states_taking,
    via_direction,
    via_factor,
)
from coachbot.sim.sudoku.alternatives import (
    Completions,
    check_placement,
    count_completions,
)
from coachbot.sim.sudoku.board import load_sudoku
from coachbot.sim.sudoku.rules import EMPTY, TRUE_RULES, cell_index, consistent
from coachbot.sim.sudoku.solver import solve


def said(events):
    return [e.data for e in events if e.kind == "coach_utterance"]


def asked(events):
    return [e.data for e in events if e.kind == "question"]


def key(data) -> str:
    return data["template"].rsplit(".", 1)[0]


# ---------------------------------------------------------------------- parsing
@pytest.mark.parametrize("text, scenario, intent, slots", [
    ("what if I put 5 in row 2, column 3?", "sudoku", "what_if", {"colour": "blue", "cell": "2,3"}),
    ("what if I put red in row 6 column 5", "sudoku", "what_if", {"colour": "red", "cell": "6,5"}),
    ("why not blue?", "sudoku", "why_not", {"alternative": "blue", "kind": "colour"}),
    ("why not go to the +10?", "two-rewards", "why_not", {"alternative": "r1", "kind": "reward"}),
    ("what about the 100?", "two-rewards", "why_not", {"alternative": "r2", "kind": "reward"}),
    ("what if I go right?", "two-rewards", "what_if", {"direction": "east"}),
    ("when do you go to the +10?", "two-rewards", "when_do_you", {"reward": "r1"}),
    ("what do you do when you're in the top-left corner?", "two-rewards", "what_do_you_do_when", {"reward": "r1"}),
    ("what if I go to row 1, column 2", "two-rewards", "what_if", {"cell": "1,2"}),
])
def test_named_entities_are_grounded(text, scenario, intent, slots):
    assert Parser(load_vocabulary(scenario)).parse(text).to_data() == {"intent": intent, "slots": slots}


# ---------------------------------------------------------------------- two-rewards: the numbers
@pytest.fixture(scope="module")
def fig32():
    return load_two_rewards(domains_dir() / "two-rewards" / "fig32.toml")


def _manhattan(a, b) -> int:
    return abs(a[0] - b[0]) + abs(a[1] - b[1])


def test_rollouts_match_shortest_paths(fig32):
    # An open grid without slip: a route's steps are Manhattan distances, its points the reward
    # minus one per step (the step reward is -1 and entering a reward cell ends the episode).
    start = fig32.start
    ten, hundred = fig32.factors[0].cell, fig32.factors[1].cell
    r = simulate(fig32, via_factor(fig32, 0), start, fig32.max_steps)
    assert (r.steps, r.total, r.end) == (_manhattan(start, ten), 10 - _manhattan(start, ten), ten)
    west = (start[0], start[1] - 1)
    r = simulate(fig32, via_direction(fig32, "west"), start, fig32.max_steps)
    assert r.steps == 1 + _manhattan(west, hundred) and r.total == 100 - r.steps


def test_the_optimal_policy_never_goes_left_or_down(fig32):
    # From every cell the +100 is worth more than the +10, so the optimal moves are up and right.
    policy = optimal_policy(fig32)
    for action in ("west", "south"):
        assert states_taking(fig32, policy, action)[0] == []
    up, rest = states_taking(fig32, policy, "north")
    assert len(up) + len(rest) == int(fig32.passable.sum()) - 2  # every non-terminal cell


def _grid(seed=1, condition="justification"):
    s = open_scenario("two-rewards", seed=seed, condition=condition)
    s.start()
    return s


def test_why_not_the_ten_is_answered_in_numbers():
    s = _grid()
    events = s.step(UserTurn.say("why not go to the +10?"))
    q, line = asked(events)[0], said(events)[-1]
    assert q["intent"] == "why_not" and q["numbers"]["target"] == ["reward", "r1"]
    alt, mine = q["numbers"]["alternative"], q["numbers"]["recommendation"]
    assert (alt["total"], alt["steps"], mine["total"], mine["steps"]) == (4.0, 6.0, 94.0, 6.0)
    assert key(line) == "grid_why_not_worse" and "90 points more" in line["text"]


def test_when_do_you_go_up_is_a_cover_of_the_policy():
    s = _grid()
    events = s.step(UserTurn.say("when do you go up?"))
    n = asked(events)[0]["numbers"]
    assert n["targets"] + n["others"] == 26 and n["complement"] is True  # most cells go up: say the rest
    assert n["claimed_others"] == 0 and n["dnf"] in said(events)[-1]["text"]


def test_silence_is_explained_with_the_decisions_numbers():
    s = _grid(seed=0)
    assert key(said(s.step(UserTurn.say("why?")))[-1]) == "grid_why_silent"
    events = s.step(UserTurn.say("up"))
    decision = next(e.data for e in events if e.kind == "decision")
    line = said(s.step(UserTurn.say("why didn't you say anything?")))[-1]
    assert decision["reason"] == "estimate_fine" and line["intent"] == "why_didnt_you"
    assert f"about {decision['numbers']['value_estimate']:g} points" in line["text"]


@pytest.mark.parametrize("condition", ["control", "none"])
def test_control_conditions_keep_the_reasons_to_themselves(condition):
    s = _grid(seed=0, condition=condition)
    events = s.step(UserTurn.say("left"))  # the justification condition warns here
    assert any(e.kind == "decision" for e in events)
    for text in ("why?", "why didn't you say anything?", "why not go to the +100?", "what if I go right?",
                 "when do you go up?", "what do you do in row 3, column 2?", "what do you think I know?", "whyy"):
        line = said(s.step(UserTurn.say(text)))[-1]
        assert key(line) == f"grid_why_{condition}", text
        assert not any(w in line["text"] for w in ("+100", "+10", "points", "%"))


@pytest.mark.parametrize("text, typed", [("why not go to the +1000?", "+1000"), ("why not go to the -10?", "-10"),
                                         ("what if I go to the 50?", "50")])
def test_rewards_the_grid_does_not_have_are_named_as_missing(text, typed):
    s = _grid()
    line = said(s.step(UserTurn.say(text)))[-1]
    assert key(line) == "grid_no_such_reward" and typed in line["text"] and "+100 in the top-right" in line["text"]


def test_points_and_steps_agree_in_number():
    s = _grid()
    assert (s.points(1), s.points(94), s.points(-1), s.steps_phrase(1), s.steps_phrase(6.43)) == (
        "1 point", "94 points", "-1 point", "1 step", "6.4 steps")


def test_play_mode_says_its_your_move_once_per_wait():
    s = _grid()
    s.step(UserTurn.say("up"))
    lines = [d["text"] for _ in range(4) for d in said(s.step(UserTurn.tick()))]
    assert len(lines) == 1 and "your move" in lines[0]
    s.step(UserTurn.say("left"))
    assert sum(len(said(s.step(UserTurn.tick()))) for _ in range(3)) == 1  # once again after the move


def test_unknown_alternatives_and_cells_get_a_clear_reply():
    s = _grid()
    assert key(said(s.step(UserTurn.say("why not the moon?")))[-1]) == "grid_alt_unknown"
    line = said(s.step(UserTurn.say("what if I go to row 9, column 9?")))[-1]
    assert key(line) == "grid_bad_cell" and "4 rows and 7 columns" in line["text"]


def test_questions_do_not_change_the_episode():
    turns = [UserTurn.tick(), UserTurn.say("what if I go right?"), UserTurn.say("when do you go up?"),
             UserTurn.tick(), UserTurn.tick()]
    plain, asking = _grid(), _grid()
    steps = [e.data for t in (turns[0], turns[3], turns[4]) for e in plain.step(t) if e.kind == "world_step"]
    with_q = [e.data for t in turns for e in asking.step(t) if e.kind == "world_step"]
    assert steps == with_q


def test_two_rewards_answers_are_deterministic():
    turns = ["why not go to the +10?", "what do you do next to the +10?", "left", "why?", "what if I go up?"]
    runs = []
    for _ in range(2):
        s = _grid(seed=4)
        runs.append([d["text"] for t in turns for d in said(s.step(UserTurn.say(t)))])
    assert runs[0] == runs[1]


# ---------------------------------------------------------------------- sudoku: the numbers
def _brute_force(board) -> int:
    empty = [i for i, v in enumerate(board) if v == EMPTY]
    n = 0
    for fill in itertools.product(range(6), repeat=len(empty)):
        b = list(board)
        for i, v in zip(empty, fill):
            b[i] = v
        n += consistent(tuple(b), TRUE_RULES)
    return n


def test_completion_counts_match_brute_force():
    rng = np.random.default_rng(5)
    full = solve((EMPTY,) * 36, TRUE_RULES)
    for _ in range(3):
        holes = rng.choice(36, size=6, replace=False)
        board = tuple(EMPTY if i in holes else v for i, v in enumerate(full))
        assert count_completions(board) == Completions(_brute_force(board), True)


def test_placements_split_the_completions():
    # Every completion puts exactly one colour in a cell: the counts after each colour sum to the count before.
    d = load_sudoku(domains_dir() / "sudoku" / "thesis.toml")
    index = cell_index((1, 2))
    checks = [check_placement(d.board, index, c) for c in range(6)]
    assert sum(c.after.count for c in checks) == checks[0].before.count == 41020
    purple = checks[5]  # touches the purple above and below it
    assert not purple.legal and purple.breaks[0] == ("neighbours_distinct", (0, 2)) and purple.after.count == 0


def _sudoku(seed=0, condition="justification"):
    s = open_scenario("sudoku", seed=seed, condition=condition)
    s.start()
    return s


def test_sudoku_what_if_reports_the_counts():
    s = _sudoku()
    events = s.step(UserTurn.say("what if I put 5 in row 2, column 3?"))
    q, line = asked(events)[0], said(events)[-1]
    check = check_placement(s.game.board, cell_index((1, 2)), 4)
    assert q["numbers"]["check"] == check.to_data()
    assert key(line) == "sd_what_if_fine" and f"{check.after.count:,}" in line["text"]


def test_sudoku_why_not_names_the_rule_and_the_safe_colours():
    s = _sudoku()
    s.step(UserTurn.say("stage yellow"))
    events = s.step(UserTurn.say("why not red?"))  # row 6 already has a red
    q, line = asked(events)[0], said(events)[-1]
    assert q["numbers"]["check"]["breaks"][0][0] == "row_unique"
    assert key(line) == "sd_why_not_breaks" and "the row rule" in line["text"]
    assert q["numbers"]["safe"] == ["yellow", "green", "blue"]


def test_sudoku_unknown_colour_occupied_and_off_board_cells():
    s = _sudoku()
    assert key(said(s.step(UserTurn.say("why not magenta?")))[-1]) == "sd_alt_unknown"
    assert key(said(s.step(UserTurn.say("what if I put red in row 1, column 3?")))[-1]) == "sd_occupied"
    assert key(said(s.step(UserTurn.say("what if I put red in row 9, column 3?")))[-1]) == "sd_bad_cell"


def test_sudoku_policy_question_counts_the_decisions():
    s = _sudoku()
    s.step(UserTurn.say("stage red"))  # doomed: warned
    events = s.step(UserTurn.say("when do you interrupt?"))
    n = asked(events)[0]["numbers"]
    assert (n["decisions"], n["doomed_seen"], n["interruptions"]) == (1, 1, 1)


def test_a_slippery_grid_samples_its_rollouts(fig32):
    from coachbot.sim.gridworld.domain import parse_two_rewards

    slippery = parse_two_rewards(fig32.source.replace("slip = 0.0", "slip = 0.2"), "slippery.toml")
    runs = [simulate(slippery, via_factor(slippery, 1), slippery.start, slippery.max_steps,
                     np.random.default_rng(3)) for _ in range(2)]
    assert runs[0] == runs[1] and runs[0].samples == 20
    assert runs[0].steps >= 6 and runs[0].total <= 94  # slipping only ever lengthens the way


def test_one_answer_logs_one_question_event():
    s = open_scenario("two-rewards", seed=1)
    s.start()
    events = s.step(UserTurn.say("what do you do when you're next to the +10?"))
    assert sum(e.kind == "question" for e in events) == 1
