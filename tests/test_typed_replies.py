"""Typed replies and commands read as people mean them: yes/no that talk on, cells with commas, names
that are not things, places listed once, study logs only where a study writes them."""

import pytest

from coachbot.dialogue.moves import MoveError, SudokuMove, parse_sudoku_move
from coachbot.parsec.answers import yes_no

COLOURS = ("red", "orange", "yellow", "green", "blue", "purple")


@pytest.mark.parametrize("text,expected", [
    ("yes, no problem", "yes"), ("yeah no worries", "yes"), ("yes, no doubt", "yes"), ("no, y is wrong", "no"),
    ("yes there's no spill", "yes"), ("yes no", None), ("no, yes", None), ("yeah nope", None), ("nope", "no"),
])
def test_yes_or_no_that_talks_on_is_not_a_contradiction(text, expected):
    assert yes_no(text) == expected


@pytest.mark.parametrize("text,cell", [
    ("place red at 1,2", (0, 1)), ("stage blue at 3,4", (2, 3)), ("put red at (1,2)", (0, 1)),
    ("stage red at 6 6", (5, 5)),
])
def test_cells_written_with_a_comma_are_cells(text, cell):
    move = parse_sudoku_move(text, COLOURS)
    assert isinstance(move, SudokuMove) and move.cell == cell


@pytest.mark.parametrize("text,word", [("stage -1", "-1"), ("stage 2.5", "2.5"), ("place 2,5", "2,5")])
def test_odd_numbers_for_a_colour_are_reported_as_typed(text, word):
    move = parse_sudoku_move(text, COLOURS)
    assert isinstance(move, MoveError) and move.word == word


def _coach(scenario, seed, text):
    from coachbot.registry import open_scenario
    from coachbot.session.turns import UserTurn

    s = open_scenario(scenario, seed=seed)
    s.start()
    s.step(UserTurn.tick())
    return [e for e in s.step(UserTurn.say(text)) if e.kind in ("coach_utterance", "question")]


def test_cleaning_words_that_name_no_object_are_not_unknown_things():
    said = _coach("cleaning", 1, "what if you leave the whole lot?")
    assert not any(e.data.get("numbers", {}).get("unknown") for e in said if e.kind == "question")
    assert "whole" not in " ".join(e.data["text"] for e in said if e.kind == "coach_utterance")
    unknown = _coach("cleaning", 1, "what if you throw away the laptop?")
    assert any(e.data.get("numbers", {}).get("unknown") == "laptop" for e in unknown if e.kind == "question")


def test_fire_rescue_lists_each_place_once():
    text = next(e.data["text"] for e in _coach("fire-rescue", 0, "why not the garage?") if e.kind == "coach_utterance")
    assert text.count("the first floor") == 1 and "fourth" not in text


def test_logs_only_for_studies_that_write_them(tmp_path, capsys):
    from coachbot.cli import main

    keep = tmp_path / "old.mcap"
    keep.write_bytes(b"x")
    assert main(["study", "hmars", "--logs", str(tmp_path), "--overwrite"]) == 2
    assert "writes no session logs" in capsys.readouterr().err and keep.exists()  # nothing deleted
