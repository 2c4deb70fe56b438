"""Sudoku answers about the named cell: "why not red at row 1 column 1?" is about row 1, column 1, not the next cell."""

from coachbot.registry import open_scenario
from coachbot.session.runner import SessionRunner
from coachbot.session.turns import UserTurn


def test_why_not_a_colour_at_a_named_cell_keeps_the_cell():
    session = open_scenario("sudoku", seed=0)
    runner = SessionRunner(session, None)
    runner.start()
    events = runner.step(UserTurn.say("why not red at row 1 column 1?"))
    said = [e.data for e in events if e.kind == "coach_utterance"]
    assert said and "row 1, column 1" in said[0]["text"]
    turn = next(e.data for e in events if e.kind == "user_turn")
    assert turn["text"] == "why not red at row 1 column 1?"
