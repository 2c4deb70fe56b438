"""The colour-Sudoku session: conditions, the coach's interruptions and why, typed moves and bad
input, the simulated player, logs that replay identically, and the no-factor case."""

import dataclasses

import pytest

from coachbot.paths import domains_dir
from coachbot.registry import SCENARIOS, open_scenario
from coachbot.session.runner import SessionRunner
from coachbot.session.replay import replay_log
from coachbot.scenarios.rare_games.sudoku import SudokuSession
from coachbot.session.turns import UserTurn
from coachbot.sim.sudoku.board import load_sudoku, parse_sudoku

THESIS = domains_dir() / "sudoku" / "thesis.toml"


def coach(events):
    return [e.data for e in events if e.kind == "coach_utterance"]


def play(turns, *, condition="justification", seed=0, target="sudoku"):
    s = open_scenario(target, seed=seed, condition=condition)
    events = s.start()
    for t in turns:
        events += s.step(UserTurn.say(t) if isinstance(t, str) else t)
    return s, events


def test_registered_with_its_conditions():
    assert SCENARIOS["sudoku"].conditions == ("justification", "control", "none")
    assert SCENARIOS["two-rewards"].conditions == ("justification", "control", "none")
    with pytest.raises(Exception, match="unknown condition"):
        open_scenario("sudoku", seed=0, condition="silent")


def test_staging_a_row_breaking_block_gets_a_justified_warning_and_why():
    # Thesis board: your first cell is row 6, column 5, next to the pre-placed red at column 6.
    s, events = play(["stage red", "why?"])
    said = coach(events)
    warn = next(d for d in said if d["template"].startswith("warn_"))
    assert warn["template"].startswith("warn_row") and "red" in warn["text"] and "row 6, column 6" in warn["text"]
    assert warn["highlight"] == [[5, 4]]
    decision = next(e.data for e in events if e.kind == "decision" and e.data["speak"])
    assert decision["factor"] == "row" and decision["breakage"]["kind"] == "row"
    assert decision["numbers"]["benefit"] > decision["numbers"]["cost"]
    assert said[-1]["intent"] == "why" and "the row rule" in said[-1]["text"]
    assert s.game.staged == 0 and not s.finished  # still staged: the player decides


def test_control_names_the_failure_only_and_none_stays_silent():
    _, events = play(["stage red", "why?"], condition="control")
    said = coach(events)
    assert any(d["template"].startswith("warn_control") for d in said)
    assert not any(d["template"].startswith(("warn_row", "warn_adjacency", "warn_victory")) for d in said)
    assert said[-1]["template"].startswith("why_control")
    s, events = play(["stage red", "place", "why?"], condition="none")
    said = coach(events)
    assert not any(d["template"].startswith("warn") for d in said)
    assert s.game.outcome == "unsolvable" and any(d["template"].startswith("halt") for d in said)
    assert said[-1]["template"].startswith("why_none")  # the reason stays unsaid


QUESTIONS = ["why?", "why didn't you warn me?", "why not blue?", "what if I put 5 in row 2, column 3?",
             "when do you interrupt?", "what do you think I know?", "whyy"]


@pytest.mark.parametrize("condition", ["control", "none"])
def test_control_conditions_never_reveal_what_the_coach_would_have_said(condition):
    # Seed 3: row 6, column 5 already has a red at column 6; staging red there dooms the board.
    s, events = play(["stage red", *QUESTIONS], condition=condition, seed=3)
    said = coach(events)
    intro = said[0]["text"]
    assert "which rule" not in intro and ("only observing" in intro) == (condition == "none")
    answers = said[-len(QUESTIONS):]
    assert [d["template"].rsplit(".", 1)[0] for d in answers] == [f"why_{condition}"] * len(QUESTIONS)
    for d in answers:
        assert not any(w in d["text"] for w in ("red", "row rule", "warned", "worth", "%"))
    assert len({d["text"] for d in answers}) > 1  # several variants


def test_a_repeated_mistake_is_explained_with_the_rule_it_breaks():
    # The red goes back after the warning, and is staged again: still the row rule, with the
    # posterior of the decision that warned (not the rule Algorithm 1 would add to h*).
    # Plain by default: each answer names the rule; its follow-up "how do you know?"
    # gives that decision's figures.
    says = ["why?", "how do you know?", "why didn't you warn me?", "details"]
    s, events = play(["stage red", "return", "stage RED", *says], seed=3)
    decisions = [e.data for e in events if e.kind == "decision"]
    assert [d["rule"]["factor"] for d in decisions] == ["row", "row"]
    why, why_details, didnt, didnt_details = coach(events)[-4:]
    p = f"{100 * decisions[-1]['rule']['p_missing']:.0f}%"
    for line, details in ((why, why_details), (didnt, didnt_details)):
        assert "the row rule" in line["text"] and "finishing rule" not in line["text"] and "%" not in line["text"]
        assert details["intent"] == "details" and "the row rule" in details["text"] and p in details["text"]


def test_watching_the_reasons_speak_of_the_players_rows():
    s = open_scenario("sudoku", seed=3)
    s.start()
    for _ in range(40):
        if s.last_warning is not None:
            break
        s.step(UserTurn.tick())
    assert s.last_warning is not None
    line = coach(s.step(UserTurn.say("why?")))[-1]["text"]
    assert "the player's" in line and " your " not in f" {line.lower()} "


def test_after_the_game_where_says_it_is_over():
    s, events = play(["stage red", "place", "where am I?"], condition="none")
    line = coach(events)[-1]
    assert line["template"].startswith("where_over") and "over" in line["text"]


@pytest.mark.parametrize("text,template,typed", [
    ("stage -1", "unknown_colour", "-1"),
    ("stage 2.5", "unknown_colour", "2.5"),
    ("what if I put 2.5 in row 2, column 3?", "sd_not_whole", "2.5"),
    ("what if I put 9 in row 0, column 3?", "sd_bad_cell", "row 0, column 3"),
    ("what if I put 9 in row 2, column 3?", "sd_no_such_colour", "9"),
])
def test_numbers_that_name_nothing_are_rejected_as_typed(text, template, typed):
    _, events = play([text], seed=3)
    line = coach(events)[-1]
    assert line["template"].rsplit(".", 1)[0] == template and typed in line["text"].lower()
    assert "1 to 6" in line["text"]


def test_typos_in_colours_and_question_words_are_tolerated():
    s, events = play(["stage rde"], seed=3)
    assert s.game.staged == 0  # red
    s, events = play(["stage 3"], seed=3)
    assert s.game.staged == 2  # yellow, as key 3 in the TUI
    _, events = play(["whyy"], seed=3)
    assert coach(events)[-1]["intent"] == "why"
    s, events = play(["stgae yellow", "palce"], seed=3)  # swapped letters in the verbs (tried in tmux)
    assert s.game.board[5 * 6 + 4] == 2  # yellow placed at row 6, column 5


def test_heeding_the_warning_return_and_go_on():
    s, events = play(["stage red", "return", "stage yellow", "place", "where am I?"])
    said = coach(events)
    assert any(d["template"].startswith("returned") for d in said)
    assert s.game.board[5 * 6 + 4] == 2 and not s.finished  # yellow at row 6, column 5
    assert "row 6, column 3" in said[-1]["text"]


@pytest.mark.parametrize("text,template", [
    ("place", "no_staged"),
    ("return", "no_staged"),
    ("stage magenta", "unknown_colour"),
    ("stage", "which_colour"),
    ("stage blue at 1 1", "wrong_cell"),
    ("blorp zzz", "didnt_catch"),
])
def test_illegal_typed_moves_get_a_clear_reply_and_the_game_goes_on(text, template):
    s, events = play([text])
    assert coach(events)[-1]["template"].startswith(template)
    assert not s.finished and s.game.human_placed == 0
    _, events = play(["stage yellow", "stage green"])
    assert coach(events)[-1]["template"].startswith("already_staged")


def test_watching_the_simulated_player_the_coach_names_the_broken_rule():
    """When a staged block directly breaks the rule the player lacks, that is the rule named."""
    base = load_sudoku(THESIS)
    checked = 0
    for lacks in ("row", "adjacency"):
        dom = dataclasses.replace(base, player=dataclasses.replace(base.player, lacks=lacks))
        for seed in range(6):
            s = SudokuSession(dom, seed=seed, backend="numpy")
            events = s.start()
            while not s.finished:
                events += s.step(UserTurn.tick())
            for e in events:
                if e.kind == "decision" and e.data["speak"] and e.data["breakage"]["kind"] in ("row", "adjacent"):
                    assert e.data["factor"] == {"row": "row", "adjacent": "adjacency"}[e.data["breakage"]["kind"]]
                    checked += 1
    assert checked >= 6


def test_the_coach_mostly_finds_a_missing_row_rule_at_its_first_warning():
    base = load_sudoku(THESIS)
    dom = dataclasses.replace(base, player=dataclasses.replace(base.player, lacks="row"))
    named = []
    for seed in range(10):
        s = SudokuSession(dom, seed=seed, backend="numpy")
        events = s.start()
        while not s.finished:
            events += s.step(UserTurn.tick())
        first = next((e.data["factor"] for e in events if e.kind == "decision" and e.data["speak"]), None)
        named.append(first)
    assert named.count("row") >= 8


def test_watch_then_take_over_resets_the_belief():
    s, events = play([UserTurn.tick(), "stage yellow"])
    assert s.mode == "play"
    beliefs = [e.data for e in events if e.kind == "comprehension"]
    assert beliefs[-1]["moves"] == 1  # only the new player's staging counts


def test_robot_plays_concurrently_and_only_completable_moves():
    s, events = play([UserTurn.tick()] * 10)
    robot = [e.data for e in events if e.kind == "world_step" and e.data["by"] == "robot"]
    assert len(robot) >= 4
    assert all(p[0] <= 2 for p in (r["position"] for r in robot))


@pytest.mark.parametrize("condition", ["justification", "control", "none"])
def test_logs_replay_identically(tmp_path, condition):
    s = open_scenario("sudoku:crowded", seed=4, condition=condition)
    log = tmp_path / "s.mcap"
    with SessionRunner(s, log) as runner:
        runner.start()
        for _ in range(12):
            runner.step(UserTurn.tick())
        runner.step(UserTurn.say("why?"))
        runner.step(UserTurn.say("stage red"))
        runner.step(UserTurn.say("place"))
    report = replay_log(log)
    assert report.identical, report.first_difference
    assert report.user_turns == 15


def test_pomegranate_and_numpy_backends_give_the_same_coach():
    dom = load_sudoku(THESIS)
    out = []
    for backend in ("numpy", "pomegranate"):
        s = SudokuSession(dom, seed=2, backend=backend)
        events = s.start()
        for _ in range(16):
            events += s.step(UserTurn.tick())
        out.append([(e.kind, e.data.get("text"), e.data.get("speak")) for e in events if e.kind != "comprehension"])
    assert out[0] == out[1]


def test_the_compliance_model_is_attached_to_the_log():
    s = open_scenario("sudoku", seed=0)
    text = s.attachments()["domain.toml"].decode()
    assert "[compliance]" in text
    assert parse_sudoku(text, "x.toml").compliance == s.compliance


def test_no_factors_means_a_uniform_belief_and_a_silent_coach():
    text = THESIS.read_text()
    text = text[:text.index("\n[[factor]]\n")]
    dom = parse_sudoku(text, "nofactors.toml")
    s = SudokuSession(dom, seed=0, backend="numpy")
    events = s.start()
    events += s.step(UserTurn.say("stage red"))
    assert not any(d["template"].startswith("warn") for d in coach(events))
    belief = [e.data for e in events if e.kind == "comprehension"][-1]
    assert [h["p"] for h in belief["hypotheses"]] == [1.0]
    assert coach(s.step(UserTurn.say("what do you think I know?")))[-1]["text"].startswith("I have nothing to go on")


@pytest.mark.parametrize("condition", ["control", "none"])
def test_once_over_the_control_conditions_offer_no_why(condition):
    # Both control conditions share the *_observing lines: no "ask why", and help lists no why-question.
    s, _ = play(["stage red", "place"], condition=condition)
    while not s.finished:
        s.step(UserTurn.tick())
    over = coach(s.step(UserTurn.tick()))
    assert [d["template"].rsplit(".", 1)[0] for d in over] == ["session_over_observing"]
    help_ = coach(s.step(UserTurn.say("help")))[-1]["text"]
    assert "why" not in over[0]["text"] and "why" not in help_.lower()
    s, _ = play(["stage red", "place"], condition="justification")
    while not s.finished:
        s.step(UserTurn.tick())
    assert "ask why" in coach(s.step(UserTurn.tick()))[0]["text"]


def test_details_before_any_decision_says_there_are_no_figures_without_sending_back_to_why():
    # Tried in tmux: "wyh?" then "how do you know?" was told to ask "why?" first, which it had just done.
    _, events = play(["why?", "how do you know?"], seed=3)
    line = coach(events)[-1]
    assert line["template"].startswith("details_none") and "no numbers" in line["text"]
    assert "first" not in line["text"]
