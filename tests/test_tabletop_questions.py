"""Contrastive and policy questions in the tabletop (PARSEC) repair, checked against the planner and
PARSEC's own scoring run independently."""

from __future__ import annotations

import pytest

from coachbot.parsec.loop import AskValue, Confirm
from coachbot.parsec.scoring import score_tree
from coachbot.parsec.vocabulary import Constraint
from coachbot.registry import open_scenario
from coachbot.session.turns import UserTurn

EXPLANATION = "Hold the mug level, you spilled my coffee"


def ticks(s, n: int) -> None:
    for _ in range(n):
        s.step(UserTurn.tick())


def said(events):
    return [e.data for e in events if e.kind == "coach_utterance"]


def asked(events):
    return [e.data for e in events if e.kind == "question"]


def key(data) -> str:
    return data["template"].rsplit(".", 1)[0]


@pytest.fixture()
def asking():
    """A handoff session whose first yes/no question is open."""
    s = open_scenario("tabletop:handoff", seed=1)
    s.start()
    ticks(s, 6)
    s.step(UserTurn.say(EXPLANATION))
    assert isinstance(s.pending, Confirm)
    return s


def test_a_constraint_the_vocabulary_cannot_express():
    s = open_scenario("tabletop:handoff", seed=1)
    s.start()
    ticks(s, 6)
    events = s.step(UserTurn.say("why not keep it away from the laptop?"))
    q, line = asked(events)[0], said(events)[-1]
    # min_distance keeps a thing away from a *person*: no constraint takes the cup, the laptop and a distance.
    assert q["numbers"]["expressible"] is False and q["slots"]["things"] == ["cup", "laptop"]
    assert key(line) == "tt_not_expressible" and "min_distance takes" in line["text"]
    assert s.phase == "asking" and s.pending is not None  # "what went wrong?" is still open


def test_why_not_compares_scores_from_the_explanation(asking):
    s = asking
    events = s.step(UserTurn.say("why not keep it above the bowl?"))
    q, lines = asked(events)[0], said(events)
    # Independently: PARSEC's scores of the user's explanation.
    scores = score_tree(s.repair.tree, s.repair.processor.process(EXPLANATION), s.domain.epsilon)
    assert q["numbers"]["constraint"] == "above(cup, receptacle)"
    assert q["numbers"]["alt_score"] == pytest.approx(scores["above(cup, receptacle)"])
    assert q["numbers"]["current_score"] == pytest.approx(scores[s.pending.node.id])
    assert q["numbers"]["alt_score"] < q["numbers"]["current_score"]
    assert key(lines[0]) == "tt_why_not_lower" and key(lines[-1]) == "tt_still_asking"
    assert isinstance(s.pending, Confirm)  # the question stays open


def test_what_if_replans_with_the_constraint(asking):
    s = asking
    q = asked(s.step(UserTurn.say("what if you kept the cup upright?")))[0]["numbers"]
    direct = s.repair.task.check((Constraint("upright", ("cup",)),))
    assert q["constraint"] == "upright(cup)" and (q["planned"], q["success"]) == (direct.planned, direct.success)
    assert direct.success
    events = s.step(UserTurn.say("what if you kept the cup 30 cm away from me?"))
    q = asked(events)[0]["numbers"]
    direct = s.repair.task.check((Constraint("min_distance", ("cup", "user", "distance")).grounded(2, 30.0),))
    assert (q["planned"], q["success"]) == (direct.planned, direct.success)
    assert key(said(events)[0]) == ("tt_what_if_unplanned" if not direct.planned else
                                    "tt_what_if_ok" if direct.success else "tt_what_if_fails")


def test_what_if_without_the_number_asks_for_one(asking):
    line = said(asking.step(UserTurn.say("what if you kept it away from me?")))[0]
    assert key(line) == "tt_what_if_number" and "cm" in line["text"]


def test_rejected_constraints_are_remembered(asking):
    s = asking
    first = s.pending.node.id
    s.step(UserTurn.say("no"))
    assert s.answered[first] == "no"
    s.answered["upright(cup)"] = "no"  # whichever question came first, say upright(cup) was turned down
    events = s.step(UserTurn.say("why didn't you keep it level?"))
    assert asked(events)[0]["numbers"]["answered"] == "no" and key(said(events)[0]) == "tt_why_not_rejected"


def test_where_are_you_says_where_in_the_repair(asking):
    events = asking.step(UserTurn.say("where are you?"))
    q, line = asked(events)[0], said(events)[-1]
    assert q["numbers"]["questions"] == asking.asked == 1 and q["numbers"]["phase"] == "asking"
    assert key(line) == "where_repair" and ": 1;" in line["text"]


def test_unknown_alternatives_get_a_clear_reply(asking):
    line = said(asking.step(UserTurn.say("why not keep the giraffe purple?")))[0]
    assert key(line) == "tt_alt_unknown" and "the laptop" in line["text"]


def test_procedure_question_and_yes_outside_a_question():
    s = open_scenario("tabletop:handoff", seed=1)
    s.start()
    q = asked(s.step(UserTurn.say("what do you do when I say no?")))[0]
    assert q["numbers"]["questions"] == 0
    ticks(s, 6)
    s.step(UserTurn.say(EXPLANATION))
    while not s.finished:
        s.step(UserTurn.tick())
    assert key(said(s.step(UserTurn.say("why not keep it upright?")))[-1]) in (
        "tt_why_not_added", "tt_why_not_rejected", "tt_why_not_unsure", "tt_why_not_score", "tt_why_not_lower")


def test_tabletop_answers_are_deterministic():
    turns = ["why not keep it above the bowl?", "what if you kept the cup upright?", "where are you?", "no",
             "why not tilt it less?"]
    runs = []
    for _ in range(2):
        s = open_scenario("tabletop:handoff", seed=1)
        s.start()
        ticks(s, 6)
        s.step(UserTurn.say(EXPLANATION))
        runs.append([d["text"] for t in turns for d in said(s.step(UserTurn.say(t)))])
    assert runs[0] == runs[1]


def test_arguments_follow_the_order_they_were_said():
    s = open_scenario("tabletop:pouring", seed=2)
    s.start()
    cup_first = asked(s.step(UserTurn.say("what if you kept the cup above the bowl?")))[0]["numbers"]
    bowl_first = asked(s.step(UserTurn.say("what if you kept the bowl above the cup?")))[0]["numbers"]
    assert (cup_first["constraint"], bowl_first["constraint"]) == ("above(cup, receptacle)", "above(receptacle, cup)")
    direct = s.repair.task.check((Constraint("above", ("receptacle", "cup")),))
    assert bowl_first["planned"] == direct.planned and cup_first["success"] is True


def test_a_question_while_the_run_plays_does_not_change_the_episode():
    """Short questions ("what if?") during the run are answered, not taken as "finish the run now"."""
    def trace(questions):
        s = open_scenario("tabletop", seed=0)
        s.start()
        steps = []
        for _ in range(6):
            for q in questions:
                s.step(UserTurn.say(q))
            steps += [e.data for e in s.step(UserTurn.tick()) if e.kind == "world_step"]
        return steps, s.phase

    assert trace(["what if?", "why didn't you?", "why not?"]) == trace([])


def test_why_not_a_tie_that_would_not_change_the_motion():
    s = open_scenario("tabletop:pouring", seed=2, condition="tree-nlp")  # a tie in Tree-NLP's ranking
    s.start()
    ticks(s, 10)
    ranked = s.step(UserTurn.say("You poured the water on the table, the bowl is over there now"))
    assert isinstance(s.pending, Confirm) and s.pending.node.id == "above(cup, receptacle)"
    events = s.step(UserTurn.say("why not keep the bowl above the cup?"))
    q, line = asked(events)[0], said(events)[0]
    # the bowl above the cup ties on score (3.50), but no motion of the cup can put the bowl above it
    assert q["numbers"]["alt_score"] == q["numbers"]["current_score"]
    assert q["numbers"]["could_change_plan"] is False and key(line) == "tt_why_not_no_effect"
    events = s.step(UserTurn.say("why not keep the cup above the bowl?"))
    assert key(said(events)[0]) == "tt_why_not_this" and asked(events)[0]["numbers"]["could_change_plan"] is True
    ranking = next(e for e in ranked if e.kind == "parsec_ranking")
    assert "above(cup, receptacle)" in ranking.data["could_change_plan"]
    assert "above(receptacle, cup)" not in ranking.data["could_change_plan"]


def test_a_confirmed_constraint_no_motion_can_keep_is_left_out():
    s = open_scenario("tabletop:pouring", seed=2, condition="tree-nlp")
    s.start()
    ticks(s, 10)
    s.step(UserTurn.say("You poured the water on the table, the bowl is over there now"))
    s.step(UserTurn.say("no"))  # to the cup above the bowl: the tie goes on to the bowl above the cup
    assert s.pending.node.id == "above(receptacle, cup)"
    lines = [key(x) for x in said(s.step(UserTurn.say("yes")))]
    assert lines[:2] == ["infeasible", "what_else"]  # no motion keeps the bowl above the cup: not added


def test_why_not_in_the_tree_condition_and_during_the_number():
    s = open_scenario("tabletop:pouring", seed=2, condition="tree")
    s.start()
    ticks(s, 10)
    s.step(UserTurn.say("You poured the water on the table, the bowl is over there now"))
    events = s.step(UserTurn.say("why not keep the cup above the bowl?"))
    assert key(said(events)[0]) == "tt_why_not_tree_order"  # the tree does not rank by the words
    # Tree-NLP asks for the number (bayes takes the stated 40 cm without asking)
    c = open_scenario("tabletop:cleaning", seed=0, condition="tree-nlp")
    c.start()
    ticks(c, 9)
    c.step(UserTurn.say("Keep the cup at least 40 cm away from me."))
    for _ in range(40):
        if isinstance(c.pending, AskValue):
            break
        c.step(UserTurn.say("yes"))
    events = c.step(UserTurn.say("why not keep the cup away from me?"))
    assert key(said(events)[0]) == "tt_why_not_number" and isinstance(c.pending, AskValue)
