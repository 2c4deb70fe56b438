"""Lifted values with units, and yes / no / "I don't know" answers."""

import pytest

from coachbot.parsec.answers import is_unsure, yes_no
from coachbot.parsec.search import NO, UNSURE, YES
from coachbot.parsec.units import ground, parse_quantity


@pytest.mark.parametrize("text,cm", [
    ("30 cm", 30.0), ("30cm", 30.0), ("a foot", 30.48), ("half a metre", 50.0), ("about 40 centimetres", 40.0),
    ("at least 25 cm or so", 25.0), ("1.5 m", 150.0), ("two and a half feet", 76.2), ("a metre and a half", 150.0),
    ("thirty centimeters", 30.0), ("12 inches", 30.48), ("30", 30.0), ("about 30, I'm sure", 30.0),
    ("a hundred mm", 10.0), ("-5 cm", -5.0), ("3 km", 300000.0),
])
def test_distances(text, cm):
    assert parse_quantity(text, "cm") == pytest.approx(cm)


@pytest.mark.parametrize("text,deg", [("20 degrees", 20.0), ("45°", 45.0), ("about thirty degrees", 30.0),
                                      ("0.5 rad", 28.6479), ("15", 15.0)])
def test_angles(text, deg):
    assert parse_quantity(text, "degrees") == pytest.approx(deg, abs=1e-3)


@pytest.mark.parametrize("text", ["I'm not sure", "a bit more", "banana", "", "far away"])
def test_no_number(text):
    assert parse_quantity(text, "cm") is None


def test_a_quantity_of_the_wrong_kind_is_no_answer():
    assert parse_quantity("30 cm", "degrees") is None
    assert parse_quantity("20 degrees", "cm") is None


def test_ground_rejects_out_of_range():
    assert ground("30 cm", "cm", 1, 150) == (30.0, None, 30.0)
    assert ground("-5 cm", "cm", 1, 150) == (None, "out_of_range", -5.0)
    assert ground("3 km", "cm", 1, 150) == (None, "out_of_range", 300000.0)
    assert ground("whatever", "cm", 1, 150) == (None, "unparsed", None)


@pytest.mark.parametrize("text,answer", [
    ("yes", YES), ("Yes, the cup", YES), ("yep", YES), ("of course", YES), ("sure thing", YES),
    ("no", NO), ("Nope.", NO), ("not really", NO), ("I don't think so", NO),
    ("I don't know", UNSURE), ("no idea", UNSURE), ("not sure", UNSURE), ("dunno", UNSURE), ("maybe", UNSURE),
    ("banana", None), ("", None), ("the bowl moved", None),
])
def test_yes_no(text, answer):
    assert yes_no(text) == answer


def test_unsure_for_value_questions():
    assert is_unsure("I don't know, sorry") and is_unsure("no idea") and not is_unsure("30 cm")
