"""The coach never makes things worse: updates show the way out, and every update is guarded.

- An exit the safe route needs and the evacuee never found is part of the update (a positive
  discrepancy), said in the same line as the fire, and learnt by the evacuee.
- Every spoken update in the SPEAR family was checked by rolling the re-planned policy out; the
  decision logs the return before and after, and silence when nothing helps.
- On generated deterministic buildings (and a hand-drawn one kept out of domains/) a coached
  episode never ends lower than a silent one, and never times out.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from coachbot.explain.guard import first_improving
from coachbot.paths import domains_dir
from coachbot.scenarios.evacuation.session import EvacuationSession
from coachbot.session.turns import UserTurn
from coachbot.sim.evacuation.building import load_building, parse_building
from coachbot.sim.evacuation.generate import generate_building

BLIND = Path(__file__).parent / "data" / "blind_warehouse.toml"


def _play(building, seed: int, condition: str):
    s = EvacuationSession(building, seed=seed, condition=condition)
    events = s.start()
    while not s.finished:
        events += s.step(UserTurn.tick())
    return s, events


def _spoken(events):
    return [e.data for e in events if e.kind == "decision" and e.data["speak"]]


# ---------------------------------------------------------------------- the way out
def test_the_update_names_the_fire_and_the_exit_they_never_found():
    b = load_building(domains_dir() / "evacuation" / "tutorial.toml")
    s, events = _play(b, 3, "coach")  # seed 3 explored only the front door, behind the fire
    assert s.exploration.exits == ("front",)
    first = _spoken(events)[0]
    assert first["reveal"]["exits"] == ["back"] and first["numbers"]["exit_needed"]
    said = next(e.data["text"] for e in events if e.kind == "coach_utterance" and "entryway" in e.data["text"])
    assert "fire" in said and "back door" in said  # one update, negative and positive together
    assert "back" in s.evacuee.belief.exits and "back" in s.estimate.exits
    assert s.evacuee.outcome == "exit" and s.evacuee.total == 88


def test_why_says_why_the_exit_was_named_and_never_claims_a_way_out_it_did_not_give():
    b = load_building(domains_dir() / "evacuation" / "tutorial.toml")
    s = EvacuationSession(b, seed=3, condition="coach")
    s.start()
    why = [e.data["text"] for e in s.step(UserTurn.say("why?")) if e.kind == "coach_utterance"][0]
    assert "never found the back door" in why and "scores 88" in why
    # the same decision, had its route still not got out, must not say it leaves them a way out
    w = s.last_warning
    s.last_warning = replace(w, numbers={**w.numbers, "after_escapes": False, "after_return": -150.0})
    short = [e.data for e in s.step(UserTurn.say("why?")) if e.kind == "coach_utterance"][0]
    assert short["template"].startswith("why_update_short")
    assert "without blocking their way out" not in short["text"] and "leaves them a way out" not in short["text"]
    assert "get them out" in short["text"] and "-150" in short["text"]


# ---------------------------------------------------------------------- the guard's numbers
def test_every_spoken_update_records_the_return_it_was_checked_against():
    b = load_building(domains_dir() / "evacuation" / "building40.toml")
    s, events = _play(b, 4, "coach")
    for d in _spoken(events):
        n = d["numbers"]
        chosen = [t for t in n["guard"] if t.get("chosen")]
        assert len(chosen) == 1 and chosen[0]["after_return"] > n["before_return"]
    # the relaxed cover of the first fire alone would trap them: it was tried and turned down
    assert not _spoken(events)[0]["numbers"]["guard"][0]["improves"]
    assert s.evacuee.outcome == "exit"


def test_first_improving_prefers_a_goal_and_falls_back_to_any_improvement():
    values = {"a": -10.0, "b": -5.0, "c": 30.0}
    goal = {"a": False, "b": False, "c": True}
    pick, tried = first_improving("abc", -20.0, values.get, str, goal.get)
    assert pick == "c" and [t["improves"] for t in tried] == [True, True, True]
    pick, tried = first_improving("ab", -20.0, values.get, str, goal.get)
    assert pick == "a" and tried[0]["chosen"] and "chosen" not in tried[1]
    assert first_improving("ab", 0.0, values.get, str)[0] is None


def test_the_spear_family_stays_silent_when_no_update_helps():
    from coachbot.scenarios.reward_tasks.coach import decide
    from coachbot.registry import open_scenario

    from coachbot.sim.reward_belief import RewardBelief

    s = open_scenario("navigation:red_cells", seed=0)
    s.start()
    world, here, prior = s.world, s.agent.state, RewardBelief("agent")  # what the agent believed before the update
    c = s.coach_params
    kw = {"threshold": c.threshold, "signs": c.signs, "k": c.rollouts, "retrain": c.retrain}
    assert decide(world, s.predicates, prior, here, **kw).speak

    class Spoiled:  # the same world, except that any update makes the plan worse
        def __getattr__(self, name):
            return getattr(world, name)

        def expected_return(self, belief, start, horizon):
            true = world.expected_return(belief, start, horizon)
            return true if belief == prior else true - 1e6

    d = decide(Spoiled(), s.predicates, prior, here, **kw)
    assert not d.speak and d.reason == "no_improvement"
    assert d.numbers["guard"] and not any(t["improves"] for t in d.numbers["guard"])


# ---------------------------------------------------------------------- never worse than silence
@pytest.mark.parametrize("name", ["tutorial", "building40"])
def test_the_readme_examples_get_out_under_the_coach(name):
    b = load_building(domains_dir() / "evacuation" / f"{name}.toml")
    for seed in range(21):
        coached, _ = _play(b, seed, "coach")
        silent, _ = _play(b, seed, "silent")
        assert coached.evacuee.outcome == "exit", (name, seed)
        assert coached.evacuee.total >= silent.evacuee.total, (name, seed)


def test_a_hand_drawn_building_kept_apart_from_the_domains():
    b = load_building(BLIND)
    trapped_before = 0
    for seed in range(10):
        coached, _ = _play(b, seed, "coach")
        silent, _ = _play(b, seed, "silent")
        trapped_before += "side" not in coached.exploration.exits
        assert coached.evacuee.outcome == "exit" and coached.evacuee.total >= silent.evacuee.total, seed
    assert trapped_before >= 5  # most evacuees never found the side door: the case the update must cover


@pytest.mark.parametrize("placement", ["route", "uniform"])
def test_generated_deterministic_buildings_are_never_left_worse(placement):
    """A seeded sweep: on deterministic buildings no coached episode ends below silence or times out,
    and at each spoken update the evacuee's own re-planned route does at least as well in truth."""
    for i in range(12):
        text = generate_building(np.random.default_rng(1000 + i), height=25, width=25, rooms=5, hallways=15,
                                 exits=3, fires=4, fire_placement=placement)
        b = parse_building(text, f"<sweep {i}>")
        silent, _ = _play(b, i, "silent")
        s = EvacuationSession(b, seed=i, condition="coach")
        s.start()
        while not s.finished:
            before = s.evacuee
            events = s.step(UserTurn.tick())
            if _spoken(events) and not s.finished:  # what it heard, judged on its own belief, not the coach's
                was = s.world.rollout_in_truth(before.belief, s.evacuee.position).total
                now = s.world.rollout_in_truth(s.evacuee.belief, s.evacuee.position).total
                assert now >= was, (placement, i)
        assert s.evacuee.outcome != "timeout" and s.evacuee.total >= silent.evacuee.total, (placement, i)


def test_fire_placement_is_checked_and_uniform_differs_from_route():
    from coachbot.sim.evacuation.generate import GenerationError

    with pytest.raises(GenerationError, match="fire_placement"):
        generate_building(np.random.default_rng(0), fire_placement="corner")
    route = generate_building(np.random.default_rng(5), fire_placement="route")
    assert route == generate_building(np.random.default_rng(5))  # the default is unchanged
    assert route != generate_building(np.random.default_rng(5), fire_placement="uniform")


def test_why_not_compares_with_the_route_they_are_really_on():
    from coachbot.sim.evacuation.world import Belief

    b = load_building(domains_dir() / "evacuation" / "tutorial.toml")
    s = EvacuationSession(b, seed=3, condition="coach")
    s.start()
    s.estimate = Belief(frozenset({"front"}))  # as before the update: only the door that burns
    events = s.step(UserTurn.say("why not the back door?"))
    text = next(e.data["text"] for e in events if e.kind == "coach_utterance")
    q = next(e.data for e in events if e.kind == "question")
    assert q["numbers"]["theirs"]["expected_return"] == -103 and q["numbers"]["recommendation"]["expected_return"] == 88
    assert "The route they are on now takes 3 steps and scores -103" in text and "scores 88" in text


def test_a_slip_into_a_cell_they_were_told_burns_is_seen_not_to():
    """85% moves: a slip can put the evacuee in a cell a relaxed cover named. It sees the cell does not
    burn (and the coach, watching, knows it), so it is not stuck there believing it stands in a fire."""
    from coachbot.bench.spear_reward import _building

    b = _building(25, 0.15, "uniform", 15)  # a seeded case that timed out before this rule
    s = EvacuationSession(b, seed=15, condition="coach")
    s.start()
    seen = 0
    while not s.finished:
        told = set(s.evacuee.belief.fires)
        s.step(UserTurn.tick())
        here = s.evacuee.position
        if here in told and not s.world.is_fire(here):
            seen += 1
            assert here not in s.evacuee.belief.fires and here not in s.estimate.fires
    assert seen and s.evacuee.outcome != "timeout"


def test_inspect_shows_what_the_guard_checked(tmp_path, capsys):
    from coachbot.cli import main

    log = tmp_path / "b40.mcap"
    assert main(["play", "evacuation:building40", "--seed", "4", "--headless", "--log", str(log)]) == 0
    capsys.readouterr()
    assert main(["inspect", str(log), "--turn", "0"]) == 0
    out = capsys.readouterr().out
    assert "checked before speaking: silence scores -115" in out
    assert "C3: -400 (not better than silence, does not get out)" in out and "<- said" in out


_CORRIDOR = """
[scenario]
id = "evacuation"
name = "Corridor"

[rewards]
exit = 100.0
fire = -100.0
step = -1.0

[dynamics]
slip = 0.0
gamma = 0.95
max_steps = 60

[coach]
threshold = -50.0
exploration_episodes = 0
exploration_steps = 1

[map]
terrain = \"\"\"
###########
E.F..S....E
###########
\"\"\"
"""


def test_missing_goals_is_the_exit_the_safe_path_needs():
    """S-bar's positive part, on a corridor: the evacuee knows only the west exit, behind the fire."""
    from coachbot.explain.spear import missing_goals, spear
    from coachbot.sim.evacuation.world import Belief, EvacuationWorld

    b = parse_building(_CORRIDOR, "<corridor>")
    w = EvacuationWorld(b)
    west, east = sorted(b.exits, key=lambda e: e.cell[1])
    start = w.grid.state_of(b.start)
    knows_west = Belief(frozenset({west.id}))
    told = knows_west.with_fires(b.fires)  # told about the fire, it has no way out it knows
    assert missing_goals(w, told, start, b.dynamics.max_steps) == (w.grid.state_of(east.cell),)
    assert missing_goals(w, knows_west.with_exits([east.id]).with_fires(b.fires), start, b.dynamics.max_steps) == ()
    result = spear(w, knows_west, start, np.eye(w.mdp.n_states, dtype=bool), np.ones(w.mdp.n_states),
                   threshold=b.coach.threshold, max_steps=b.dynamics.max_steps, reveal=True)
    assert result.revealed == (w.grid.state_of(east.cell),) and w.is_goal(result.desired[-1])
    assert not result.no_alternative
    # without the east exit in the building, no desired path reaches a goal: "no alternative" from round 1
    walled = parse_building(_CORRIDOR.replace("S....E", "S....#"), "<corridor, one exit>")
    w2 = EvacuationWorld(walled)
    only = Belief(frozenset(e.id for e in walled.exits))
    r2 = spear(w2, only, w2.grid.state_of(walled.start), np.eye(w2.mdp.n_states, dtype=bool),
               np.ones(w2.mdp.n_states), threshold=walled.coach.threshold, max_steps=walled.dynamics.max_steps, reveal=True)
    assert r2.no_alternative and r2.revealed == () and r2.case in (1, 2)
