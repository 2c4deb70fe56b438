"""The evacuation session: determinism, the coach's warnings, answers, and replay of its log."""

import numpy as np
import pytest

from coachbot.scenarios.evacuation.coach import decide
from coachbot.errors import CoachbotError
from coachbot.registry import open_scenario
from coachbot.session.runner import SessionRunner
from coachbot.session.reader import read_log
from coachbot.session.replay import replay_log
from coachbot.session.turns import UserTurn
from coachbot.sim.evacuation.building import load_building
from coachbot.sim.evacuation.evacuee import explore
from coachbot.sim.evacuation.world import Belief, EvacuationWorld
from coachbot.registry import SCENARIOS


def play(seed=0, target="evacuation", condition=None, says=("why?",)):
    session = open_scenario(target, seed=seed, condition=condition)
    events = session.start()
    for text in says:
        events += session.step(UserTurn.say(text))
    while not session.finished:
        events += session.step(UserTurn.tick())
    return session, events


def lines(events):
    return [e.data["text"] for e in events if e.kind == "coach_utterance"]


def test_same_seed_same_session_byte_for_byte():
    _, a = play(seed=4)
    _, b = play(seed=4)
    assert [e.to_json() for e in a] == [e.to_json() for e in b]


def test_default_map_coach_warns_and_the_evacuee_escapes():
    session, events = play(seed=0)
    decisions = [e for e in events if e.kind == "decision"]
    spoken = [d for d in decisions if d.data["speak"]]
    assert spoken, "the tutorial's evacuee heads for the fire, so the coach must warn"
    assert spoken[0].data["reason"] == "spear_update"
    n = spoken[0].data["numbers"]
    assert n["case"] == 1 and n["plan_return"] <= n["threshold"] < n["after_return"]
    assert n["plan_return"] < n["safe_return"]
    warn = next(e for e in events if e.kind == "coach_utterance" and e.data["template"].startswith("spear_"))
    assert warn.data["highlight"], "the update names cells for the TUI to highlight"
    assert spoken[0].data["update"]["dnf"] in warn.data["text"]
    end = next(e for e in events if e.kind == "episode_end")
    assert end.data["outcome"] == "exit"
    assert session.view().outcome == "exit"


def test_silent_condition_lets_the_evacuee_walk_into_fire():
    _, events = play(seed=0, condition="silent", says=())
    assert not any(e.kind == "coach_utterance" and e.data["template"].startswith("spear_") for e in events)
    assert any(e.kind == "decision" and e.data["reason"] == "condition_silent" for e in events)
    end = next(e for e in events if e.kind == "episode_end")
    assert end.data["outcome"] == "fire"
    assert end.data["return"] < 0


def test_every_tick_logs_a_decision_with_numbers():
    _, events = play(seed=1, says=())
    ticks = sum(1 for e in events if e.kind == "user_turn")
    ends = sum(1 for e in events if e.kind == "episode_end")
    decisions = [e for e in events if e.kind == "decision"]
    # One decision at the start and one after every tick that did not end the episode.
    assert len(decisions) == 1 + ticks - ends
    for d in decisions:
        assert {"plan_return", "threshold", "plan_steps"} <= set(d.data["numbers"])


def test_why_answers_from_the_recorded_reasons():
    session, events = play(seed=0)
    why = next(e for e in events if e.kind == "coach_utterance" and e.data.get("intent") == "why")
    n = next(e for e in events if e.kind == "decision" and e.data["speak"]).data["numbers"]
    assert f"{n['plan_return']:g}" in why.data["text"]
    assert f"{n['after_return']:g}" in why.data["text"]
    assert f"{n['safe_return']:g}" in why.data["text"]


def test_nonsense_and_control_intents():
    session = open_scenario("evacuation", seed=0)
    session.start()
    reply = lines(session.step(UserTurn.say("blorp zzz qq")))
    assert reply and reply[0].startswith(("I didn't catch that", "Sorry, I didn't catch that"))
    assert "why?" in reply[0]
    assert lines(session.step(UserTurn.say("")))  # empty text is answered too, not a crash
    said = lines(session.step(UserTurn.say("where are you?")))[0]
    again = lines(session.step(UserTurn.say("repeat")))[0]
    assert said in again
    help_line = lines(session.step(UserTurn.say("help")))[0]
    assert "quit" in help_line
    out = session.step(UserTurn.say("quit"))
    assert any(e.kind == "episode_end" and e.data["outcome"] == "quit" for e in out)
    assert session.finished


def test_templates_never_repeat_back_to_back():
    session, _ = play(seed=0, says=())
    used = []
    for _ in range(12):
        used += [e.data["template"] for e in session.step(UserTurn.say("blorp")) if e.kind == "coach_utterance"]
    assert all(a != b for a, b in zip(used, used[1:]))


def test_unknown_condition_is_a_clear_error():
    with pytest.raises(CoachbotError, match="unknown condition .loud.*coach, baseline, exact, raw, silent"):
        open_scenario("evacuation", seed=0, condition="loud")


def test_step_before_start_is_an_error():
    session = open_scenario("evacuation", seed=0)
    with pytest.raises(CoachbotError, match="start"):
        session.step(UserTurn.tick())


def test_exploration_is_seeded_and_finds_exits():
    b = load_building(SCENARIOS["evacuation"].default_path())
    a = explore(b, np.random.default_rng(5))
    assert a == explore(b, np.random.default_rng(5))
    assert a.exits and set(a.exits) <= {e.id for e in b.exits}


def test_spear_update_steers_the_plan_away_from_fire():
    from coachbot.dialogue.templates import spear_templates
    from coachbot.explain.predicates import building_predicates, with_composites

    b = load_building(SCENARIOS["evacuation"].default_path())
    world = EvacuationWorld(b)
    spear = spear_templates()
    preds = with_composites(building_predicates(b, world.grid, templates=spear), 2, templates=spear)
    believed = Belief(frozenset(e.id for e in b.exits))  # knows every exit, no fires
    d = decide(world, preds, believed, b.start)
    assert d.speak and d.targets and all(world.is_fire(c) for c in d.targets)
    assert set(d.targets) <= set(d.claimed)  # the cover covers S-bar
    after = believed.with_fires(d.claimed)
    plan = world.rollout_in_truth(after, b.start)
    assert world.exit_at(world.cell(plan.states[-1])) is not None
    assert not any(world.is_fire(world.cell(s)) for s in plan.states)
    assert not decide(world, preds, after, b.start).speak  # nothing more to say


@pytest.mark.parametrize("condition,style", [("coach", "C3"), ("baseline", "C3"), ("exact", "C2"), ("raw", "C1")])
def test_update_styles_in_the_session(condition, style):
    _, events = play(seed=0, condition=condition, says=())
    spoken = [e for e in events if e.kind == "decision" and e.data["speak"]]
    assert spoken
    n = spoken[0].data["numbers"]
    if condition == "exact" and spoken[0].data["reason"] == "no_cover":
        style = "C1"  # no predicate lies inside the fires: an exact cover falls back to naming the cells
    assert n["style"] == style
    assert {"overstatement", "understatement", "claimed"} <= set(n)
    if style == "C1":
        assert n["overstatement"] == 0 and n["understatement"] == 0
    said = next(e for e in events if e.kind == "coach_utterance" and e.data["template"].startswith("spear_"))
    if condition == "baseline":
        assert said.data["text"].startswith("There's a bad reward in")
    assert next(e for e in events if e.kind == "episode_end").data["outcome"] == "exit"


@pytest.mark.parametrize("target", ["evacuation:tutorial", "evacuation:office", "evacuation:office_stochastic",
                                    "evacuation:building40"])
def test_log_replays_identically(tmp_path, target):
    log = tmp_path / "s.mcap"
    session = open_scenario(target, seed=2)
    with SessionRunner(session, log) as runner:
        runner.start()
        runner.step(UserTurn.say("why?"))
        for _ in range(15):
            if runner.finished:
                break
            runner.step(UserTurn.tick())
        runner.step(UserTurn.say("where are you?"))
        n = len(runner.events)
    contents = read_log(log)
    assert contents.complete and len(contents.events) == n
    assert contents.metadata["coachbot"]["scenario"] == "evacuation"
    assert contents.attachments["domain.toml"].decode() == session.building.source
    report = replay_log(log)
    assert report.identical, report.first_difference
    assert report.compared == n


def test_replay_detects_a_changed_event(tmp_path):
    from coachbot.session.events import Event
    from coachbot.session.recorder import SessionRecorder

    log = tmp_path / "s.mcap"
    session = open_scenario("evacuation", seed=0)
    events = session.start() + session.step(UserTurn.say("why?"))
    with SessionRecorder(log, metadata=session.metadata(), attachments=session.attachments()) as rec:
        for i, e in enumerate(events):
            if e.kind == "coach_utterance" and e.data.get("intent") == "why":
                e = Event(e.kind, e.turn, {**e.data, "text": "something else"})
            rec.write(e, i)
    report = replay_log(log)
    assert not report.identical
    assert report.first_difference["expected"]["data"]["text"] == "something else"


def test_truncated_log_replays_up_to_the_break(tmp_path):
    log = tmp_path / "s.mcap"
    with SessionRunner(open_scenario("evacuation", seed=0), log) as runner:
        runner.start()
        for _ in range(6):
            runner.step(UserTurn.tick())
    data = log.read_bytes()
    from mcap.reader import make_reader

    with open(log, "rb") as f:  # cut inside the chunk of turn 4 (one chunk per turn)
        chunk = make_reader(f).get_summary().chunk_indexes[4]
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: chunk.chunk_start_offset + chunk.chunk_length // 2])
    report = replay_log(cut)
    assert report.truncated
    assert report.identical
    assert 0 < report.compared < len(runner.events)


def test_the_session_takes_its_conditions_from_the_registry():
    from coachbot.scenarios.evacuation.session import EvacuationSession

    assert EvacuationSession.conditions() == SCENARIOS["evacuation"].conditions
    with pytest.raises(CoachbotError, match="expected one of coach, baseline"):
        open_scenario("evacuation", seed=0, condition="loud")


def test_once_over_the_silent_condition_does_not_offer_why():
    # "why?" only says "I'm only observing" in the silent condition, so its "it's over" doesn't offer it.
    for condition, key in (("silent", "session_over_observing"), (None, "session_over")):
        session, _ = play(seed=0, condition=condition, says=())
        said = [e.data for e in session.step(UserTurn.tick()) if e.kind == "coach_utterance"]
        assert [d["template"].rsplit(".", 1)[0] for d in said] == [key]
        assert ("ask why" in said[0]["text"]) == (condition is None)
