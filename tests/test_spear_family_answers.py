"""What the SPEAR family's coaches (evacuation, navigation, fire rescue, cleaning) say, checked
across scenarios and conditions: the silent control gives nothing away, every spoken cell is
counted from 1 (events stay 0-based), names the world has not got are said to be missing, counts
agree with their nouns, and an answer does not contradict the warning before it.
"""

from __future__ import annotations

import re

import pytest

from coachbot.registry import open_scenario
from coachbot.registry import SCENARIOS
from coachbot.session.turns import UserTurn

FAMILY = ("evacuation", "evacuation:office_stochastic", "navigation", "fire-rescue", "cleaning")
#: Questions every scenario of the family takes (a contrast with a name of each scenario follows).
QUESTIONS = ("why?", "why didn't you warn them?", "where are you?", "why?")
CONTRAST = {"evacuation": "why not the back door?", "evacuation:office_stochastic": "why not the west exit?",
            "navigation": "why not go through the red cells?", "fire-rescue": "what if I go to the second floor?",
            "cleaning": "what if you leave the mug?"}


def _conditions(target: str) -> tuple[str, ...]:
    return SCENARIOS[target.split(":")[0]].conditions


def _run(target: str, *, seed: int = 0, condition: str = "coach", ticks: int = 2, says=()):
    s = open_scenario(target, seed=seed, condition=condition)
    events = list(s.start())
    for _ in range(ticks):
        events += s.step(UserTurn.tick())
    for text in says:
        events += s.step(UserTurn.say(text))
    return s, events


def _said(events) -> list[dict]:
    return [e.data for e in events if e.kind == "coach_utterance"]


def _answer(s, text: str) -> dict:
    said = _said(s.step(UserTurn.say(text)))
    assert len(said) == 1, said
    return said[0]


CASES = [(t, c) for t in FAMILY for c in _conditions(t)]


@pytest.mark.parametrize(("target", "condition"), CASES)
def test_intro_matches_the_condition_and_the_silent_coach_reveals_nothing(target, condition):
    _, events = _run(target, condition=condition, says=(*QUESTIONS, CONTRAST[target]))
    said = _said(events)
    intro = said[0]
    silent = condition == "silent"
    assert intro["template"].split(".")[0].endswith("_silent") == silent
    if silent:
        assert "speak up" not in intro["text"] and "whenever I speak" not in intro["text"]
        answers = [d for d in said if d.get("intent") in ("why", "why_didnt_you", "why_not", "what_if")]
        assert len(answers) == 4
        for d in answers:
            assert d["template"].split(".")[0] in ("why_observing", "observing_contrast"), d
            assert not re.search(r"\d", d["text"]), d["text"]  # no score, threshold or cell leaks
        # Nothing unprompted after the intro; the decisions (what it would have said) stay in the log.
        assert all("intent" in d for d in said[1:] if d["template"].split(".")[0] not in ("escaped", "burned",
                                                                                        "timed_out", "reached"))
        assert all(not e.data["speak"] for e in events if e.kind == "decision")
    else:
        whys = [d for d in said if d.get("intent") == "why"]
        assert whys and not any(d["template"].startswith("why_observing") for d in whys)


@pytest.mark.parametrize(("target", "condition"), CASES)
def test_counts_agree_with_their_nouns(target, condition):
    _, events = _run(target, condition=condition, ticks=3, says=(*QUESTIONS, "why?", CONTRAST[target]))
    for d in _said(events):
        text = d["text"]
        assert "(s)" not in text, text
        assert not re.search(r"(?<![\d.])1 (steps|cells|predicates|objects|states|things)\b", text), text
        assert "My route is no better: my route" not in text
        if target.startswith("evacuation"):  # the intro says "they": so does every answer
            assert "your route" not in text and "you ran" not in text, text


@pytest.mark.parametrize("target", ["navigation", "fire-rescue", "cleaning"])
def test_spear_why_is_said_in_more_than_one_way(target):
    s, _ = _run(target, ticks=1)
    templates = {_answer(s, "why?")["template"] for _ in range(4)}
    assert len(templates) >= 2


# ---------------------------------------------------------------------- cells counted from 1
_ROW_COL = re.compile(r"row (\d+), column (\d+)")
_TUPLE = re.compile(r"\((\d+), (\d+)(?:-(\d+))?\)")


def _tuples(text: str) -> set[tuple[int, int]]:
    """The cells of C1-style "(3, 4-7), (5, 2)" lists, as said."""
    out = set()
    for m in _TUPLE.finditer(text):
        r, c0, c1 = int(m.group(1)), int(m.group(2)), int(m.group(3) or m.group(2))
        out |= {(r, c) for c in range(c0, c1 + 1)}
    return out


@pytest.mark.parametrize("target", ["evacuation", "navigation", "fire-rescue"])
def test_where_are_you_speaks_the_event_position_from_1(target):
    s, events = _run(target, ticks=2)
    here = [e.data["position"] for e in events if e.kind == "world_step"][-1]
    m = _ROW_COL.search(_answer(s, "where are you?")["text"])
    assert m and (int(m.group(1)), int(m.group(2))) == (here[0] + 1, here[1] + 1)


@pytest.mark.parametrize(("target", "seed"), [("evacuation", 0), ("navigation", 0), ("navigation", 1),
                                              ("fire-rescue", 0)])
def test_raw_updates_list_the_highlighted_cells_from_1(target, seed):
    _, events = _run(target, seed=seed, condition="raw", ticks=3)
    updates = [d for d in _said(events) if "highlight" in d and "(row, column)" in d["text"]]
    assert updates
    for d in updates:
        lit = {(r + 1, c + 1) for r, c in d["highlight"]}
        assert lit and lit <= _tuples(d["text"].split(":", 1)[1]), d


def test_policy_answers_list_cells_from_1():
    s, _ = _run("navigation", seed=1, ticks=1)
    text = _answer(s, "what do you do when you're on a red cell?")["text"]
    red = {tuple(c) for c in next(c for c in s.domain.colours if c.name.lower() == "red").cells}
    listed = _tuples(text)
    assert listed and {(r - 1, c - 1) for r, c in listed} <= red, (text, sorted(red))


def test_a_cell_asked_for_from_1_is_that_cell():
    s, _ = _run("navigation", seed=1, ticks=1)
    target = s.target({"cell": "2,3"})
    assert [s.world.cell(x) for x in target.states] == [(1, 2)] and target.place == "row 2, column 3"
    assert "row 2, column 3" in _answer(s, "what if you go to row 2, column 3?")["text"]


# ---------------------------------------------------------------------- names
def _question(events) -> dict:
    return next(e.data for e in events if e.kind == "question")


def test_a_partial_object_name_is_that_object():
    s, _ = _run("cleaning", seed=1, ticks=1)
    events = s.step(UserTurn.say("what if you leave the banana?"))
    assert _question(events)["numbers"]["target"] == ["object", "banana_peel"]
    assert "the banana peel" in _said(events)[0]["text"]


def test_an_object_the_table_has_not_got_is_said_to_be_missing():
    s, _ = _run("cleaning", seed=1, ticks=1)
    for text in ("what if you throw away the laptop?", "why didn't you throw away the laptop?"):
        said = _answer(s, text)
        assert said["template"].startswith("no_such_object") and "laptop" in said["text"]
        assert "the banana peel" in said["text"] and "the mug" in said["text"]


def test_a_type_with_one_object_is_said_by_that_object():
    s, _ = _run("cleaning", seed=1, ticks=1)
    said = _answer(s, "why didn't you throw away the wrapper?")
    assert "the chip bag" in said["text"] and "wrappers" not in said["text"]


def test_an_exit_the_building_has_not_got_is_not_a_step_that_way():
    s, _ = _run("evacuation:office_stochastic", ticks=1)
    said = _answer(s, "why not the north exit?")
    assert said["template"].startswith("no_such_exit") and "north exit" in said["text"]
    assert "step north" not in said["text"] and "the front entrance" in said["text"]
    assert "step north" in _answer(s, "why not north?")["text"]  # a bare direction is still a step


def test_a_floor_the_building_has_not_got_is_not_the_first_floor():
    s, _ = _run("fire-rescue", ticks=1)
    said = _answer(s, "what if I go to the fourth floor?")
    assert said["template"].startswith("no_such_floor") and "fourth floor" in said["text"]
    assert "first floor" in said["text"]  # in the list of floors there are, not as the answer
    assert _answer(s, "what if I go to the floor?")["template"].startswith("which_floor")
    assert "second floor" in _answer(s, "what if I go to the second floor?")["text"]
    assert "on the first floor" in _answer(s, "what do you do on this floor?")["text"].lower()


# ---------------------------------------------------------------------- consistency with a warning
def test_a_route_through_a_warned_region_says_where_its_fire_is():
    s, events = _run("evacuation:office_stochastic", seed=4, ticks=5)
    assert any("lobby" in d["text"] and "fire" in d["text"] for d in _said(events))
    events = s.step(UserTurn.say("what if I go through the lobby?"))
    text = _said(events)[0]["text"]
    fire = _question(events)["numbers"]["region_fire"]
    assert fire and "The fire in the lobby is only at" in text
    assert _tuples(text) == {(r + 1, c + 1) for r, c in fire}


def test_asking_never_changes_the_evacuation_episode():
    def steps(says):
        s = open_scenario("evacuation:office_stochastic", seed=2)
        s.start()
        out = []
        for i in range(8):
            if i == 3:
                for text in says:
                    s.step(UserTurn.say(text))
            out += [e.data for e in s.step(UserTurn.tick()) if e.kind in ("world_step", "decision")]
        return out

    assert steps(()) == steps(("what if I go through the lobby?", "why not the west exit?"))
