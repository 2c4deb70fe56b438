"""The evacuation coach answering why not / what if / what do you do when / when do you / why didn't you."""

import re

import pytest

from coachbot.registry import open_scenario
from coachbot.session.runner import SessionRunner
from coachbot.session.reader import read_log
from coachbot.session.replay import replay_log
from coachbot.session.turns import UserTurn
from coachbot.sim.evacuation import alternatives as alt
from coachbot.sim.evacuation import policy_questions as pq
from coachbot.sim.evacuation.building import default_building_path, load_building
from coachbot.sim.evacuation.world import EvacuationWorld


def ask(session, text):
    events = session.step(UserTurn.say(text))
    said = [e for e in events if e.kind == "coach_utterance"]
    assert len(said) == 1
    return said[0].data


@pytest.fixture
def tutorial():
    s = open_scenario("evacuation", seed=0)
    s.start()
    return s


def test_why_not_rolls_out_the_alternative_with_its_numbers(tutorial):
    w, here = tutorial.world, tutorial.evacuee.position
    front = alt.simulate(w, alt.via_exit(w, w.building.exit_by_id("front")), here)
    mine = alt.simulate(w, alt.recommendation(w), here)
    assert front.p_fire == 1.0 and mine.p_fire == 0.0 and mine.exit_id == "back"
    said = ask(tutorial, "why not the front door?")
    assert said["intent"] == "why_not" and said["template"].startswith("why_not_worse")
    text = said["text"]
    assert f"{front.steps:g} steps and scores {front.expected_return:g}" in text
    assert f"{mine.steps:g} steps and scores {mine.expected_return:g}" in text
    assert "fire in the entryway" in text and "the back door" in text


def test_what_if_through_a_region_and_a_cell(tutorial):
    said = ask(tutorial, "what happens if they go through the kitchen?")
    assert said["intent"] == "what_if" and "Going through the kitchen" in said["text"]
    # cells are said counted from 1 (row 2, column 2 is the 0-based cell (1, 1), a floor square)
    assert not tutorial.building.is_wall((1, 1))
    said = ask(tutorial, "what if they go to row 2, column 2?")
    assert said["intent"] == "what_if" and "row 2, column 2" in said["text"]
    asked = [e for e in tutorial.step(UserTurn.say("what if they go to row 2, column 2?")) if e.kind == "question"]
    assert asked and asked[0].data["slots"]["cell"] == "2,2"


def test_what_if_region_route_really_enters_the_region():
    w = EvacuationWorld(load_building(default_building_path()))
    kitchen = w.building.region_by_id("kitchen")
    phases = alt.via_cells(w, kitchen.cells)
    # Follow phase one by hand: its policy reaches the kitchen from the start.
    s = w.grid.state_of(w.building.start)
    for _ in range(50):
        if s in phases[0].goal:
            break
        a = int(phases[0].policy[s])
        s = int(w.grid.mdp.next_states[a, s, 0])
    assert w.cell(s) in kitchen.cells


def test_stochastic_answers_sample_with_the_coach_rng():
    def run():
        s = open_scenario("evacuation:office_stochastic", seed=3)
        s.start()
        return ask(s, "why not the front entrance?")["text"]

    first = run()
    assert first == run()  # same seed, same turns: same sampled rollouts
    assert re.search(r"over 20 tries", first, re.I) and "% of the time" in first


def test_when_do_you_go_north_describes_exactly_where_the_policy_goes_north(tutorial):
    said = ask(tutorial, "when do you go north?")
    assert said["intent"] == "when_do_you"
    w = tutorial.world
    policy = w.policy(tutorial.estimate)
    believed_fires = [w.grid.state_of(c) for c in tutorial.estimate.fires]
    yes, no = pq.states_taking(w, policy, "north", believed_fires)
    assert yes and f"{len(yes)} of the {len(yes) + len(no)}" in said["text"]
    update = pq.describe_states(w, tutorial.predicates, yes, no, tutorial.templates)
    assert set(yes) <= set(update.states)  # the description covers every state that goes north
    assert update.dnf in said["text"]


def test_what_do_you_do_when_in_a_region_lists_its_actions(tutorial):
    said = ask(tutorial, "what do you do when you're in the kitchen?")
    assert said["intent"] == "what_do_you_do_when"
    by_action = pq.actions_in(tutorial.world, tutorial.world.policy(tutorial.estimate),
                              tutorial.building.region_by_id("kitchen").cells)
    top = next(iter(by_action))
    assert f"go {top}" in said["text"]
    for action in list(by_action)[1:]:
        assert action in said["text"]


def test_when_do_you_take_an_exit_uses_rollouts(tutorial):
    said = ask(tutorial, "when do you take the back door?")
    assert "the back door" in said["text"] and said["intent"] == "when_do_you"


def test_why_didnt_you(tutorial):
    said = ask(tutorial, "why didn't you warn them?")
    assert said["intent"] == "why_didnt_you" and "the entryway" in said["text"]  # it did warn
    said = ask(tutorial, "why didn't you go north?")
    assert said["intent"] == "why_didnt_you" and "step north" in said["text"]
    quiet = open_scenario("evacuation", seed=0, condition="silent")
    quiet.start()
    said = ask(quiet, "why didn't you warn them?")
    assert said["intent"] == "why_didnt_you" and said["template"].startswith("why_observing")


def test_unknown_places_and_missing_slots_get_a_helpful_reply(tutorial):
    said = ask(tutorial, "why not the attic?")
    assert said["template"].startswith("alt_unknown") and "the kitchen" in said["text"]
    assert ask(tutorial, "when do you?")["template"].startswith("when_do_you_what")
    assert ask(tutorial, "what do you do")["template"].startswith("wdydw_what")
    said = ask(tutorial, "zxcv qwer")
    assert said["intent"] == "unknown" and "why not the front door?" in said["text"]


def test_questions_after_the_end(tutorial):
    while not tutorial.finished:
        tutorial.step(UserTurn.tick())
    assert ask(tutorial, "what if they go north?")["template"].startswith("session_over")


def test_variants_never_repeat_back_to_back(tutorial):
    templates = [ask(tutorial, "what if they go through the hallway?")["template"] for _ in range(6)]
    assert all(a != b for a, b in zip(templates, templates[1:]))


@pytest.mark.parametrize("target", ["evacuation:tutorial", "evacuation:office_stochastic"])
def test_question_log_replays_identically(tmp_path, target):
    log = tmp_path / "q.mcap"
    session = open_scenario(target, seed=1)
    questions = ["why not north?", "what if they go through the kitchen?", "when do you go east?",
                 "what do you do when you're in the lobby?", "why didn't you warn them?"]
    with SessionRunner(session, log) as runner:
        runner.start()
        for q in questions:
            runner.step(UserTurn.say(q))
            runner.step(UserTurn.tick())
        n = len(runner.events)
    assert read_log(log).complete
    report = replay_log(log)
    assert report.identical, report.first_difference
    assert report.compared == n


def test_every_shipped_building_answers_every_question():
    for name in ("tutorial", "office", "building40"):
        s = open_scenario(f"evacuation:{name}", seed=0)
        s.start()
        b = s.building
        region = b.regions[0].phrase if b.regions else "the north"
        for q in (f"why not {b.exits[-1].phrase}?", f"what if they go through {region}?", "when do you go west?",
                  f"what do you do when you're in {region}?", f"when do you take {b.exits[0].phrase}?"):
            said = ask(s, q)
            assert said["intent"] != "unknown", (name, q)
            assert "{" not in said["text"]


def test_answers_log_the_numbers_they_are_phrased_from(tutorial):
    events = tutorial.step(UserTurn.say("why not the front door?"))
    record = next(e for e in events if e.kind == "question")
    n = record.data["numbers"]
    assert record.data["intent"] == "why_not" and n["target"] == ["exit", "front"]
    assert n["alternative"]["p_fire"] == 1.0 and n["recommendation"]["exit"] == "back"
    said = next(e for e in events if e.kind == "coach_utterance").data["text"]
    assert f"scores {n['alternative']['expected_return']:g}" in said
    events = tutorial.step(UserTurn.say("when do you go north?"))
    n = next(e for e in events if e.kind == "question").data["numbers"]
    assert n["targets"] >= 1 and n["dnf"] in next(e for e in events if e.kind == "coach_utterance").data["text"]
