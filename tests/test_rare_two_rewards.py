"""The two-rewards gridworld of thesis Fig. 3.2/3.3: the inference, the session, its log, its loader."""

import numpy as np
import pytest

from coachbot.errors import DomainError
from coachbot.mind.comprehension import ComprehensionFilter
from coachbot.paths import domains_dir
from coachbot.registry import open_scenario
from coachbot.scenarios.rare_games import sudoku_questions
from coachbot.scenarios.rare_games import two_rewards_questions
from coachbot.session.runner import SessionRunner
from coachbot.scenarios.rare_games.observing import REASON_QUESTIONS
from coachbot.session.replay import replay_log
from coachbot.session.turns import UserTurn
from coachbot.sim.gridworld.domain import load_two_rewards, parse_two_rewards

FIG32 = domains_dir() / "two-rewards" / "fig32.toml"


def posterior_after(path, backend="numpy"):
    d = load_two_rewards(FIG32)
    hyps, g = d.hypotheses(), d.true_grid
    f = ComprehensionFilter(2, backend=backend)
    for a, b in zip(path, path[1:]):
        f.observe(hyps.move_log_likelihood(np.arange(4), g.state_of(a), g.state_of(b)))
    return d.space, f.posterior()


@pytest.mark.parametrize("backend", ["numpy", "pomegranate"])
def test_a_path_towards_the_plus_10_means_the_agent_does_not_know_r2(backend):
    """Fig. 3.3: moving from s2 towards the +10 cell: most likely it knows r1 but not r2."""
    space, post = posterior_after([(3, 3), (3, 2), (2, 2), (2, 1), (1, 1)], backend)
    best = int(np.argmax(post))
    assert space.ids(best) == ("r1",)
    assert space.missing(best) == ("r2",)
    assert space.marginals(post)[space.position("r2")] < 0.1


def test_a_path_towards_the_plus_100_means_it_knows_r2():
    space, post = posterior_after([(3, 3), (3, 4), (2, 4), (2, 5), (1, 5)])
    assert "r2" in space.ids(int(np.argmax(post)))


def test_no_move_yet_is_a_uniform_belief():
    space, post = posterior_after([(3, 3)])
    assert np.allclose(post, 0.25)


def run(target, condition, turns, seed=0):
    s = open_scenario(target, seed=seed, condition=condition)
    events = s.start()
    for t in turns:
        events += s.step(t)
    return s, events


def coach(events):
    return [e.data for e in events if e.kind == "coach_utterance"]


def test_watching_the_agent_the_coach_tells_it_about_the_plus_100():
    s, events = run("two-rewards", "justification", [UserTurn.tick()] * 3)
    warnings = [d for d in coach(events) if d["template"].startswith("warn_grid")]
    decisions = [e.data for e in events if e.kind == "decision" and e.data["speak"]]
    assert warnings and decisions[0]["factor"] == "r2"
    assert "+100" in warnings[0]["text"] or "100 points" in warnings[0]["text"]
    events = s.step(UserTurn.say("why?"))
    assert "+100 in the top-right corner" in coach(events)[0]["text"]


def test_control_names_no_reason_and_none_never_interrupts():
    _, events = run("two-rewards", "control", [UserTurn.tick()] * 3)
    assert any(d["template"].startswith("warn_grid_control") for d in coach(events))
    s, events = run("two-rewards", "none", [UserTurn.tick()] * 40)
    assert not any(d["template"].startswith("warn_grid") for d in coach(events))
    assert s.finished
    assert any(e.kind == "decision" and e.data["reason"] == "condition_none" for e in events)


def test_playing_with_typed_moves_and_bad_input():
    s, events = run("two-rewards", "justification",
                    [UserTurn.say("left"), UserTurn.say("go sideways"), UserTurn.say("blorp"), UserTurn.say("up")])
    texts = [d["text"] for d in coach(events)]
    assert s.mode == "play" and not s.finished
    assert any("You move left" in t for t in texts)
    assert any(d["template"].startswith("grid_unknown_move") for d in coach(events))
    assert any(d["template"].startswith("didnt_catch") for d in coach(events))
    assert any(d["template"].startswith("warn_grid") for d in coach(events))


def test_staying_put_is_said_as_staying_not_as_moving_nowhere():
    s, events = run("two-rewards", "none", [UserTurn.say("stay")])
    replies = [d for d in coach(events) if d.get("intent") == "move"]
    assert replies[-1]["template"].startswith("grid_stayed")
    assert "nowhere" not in replies[-1]["text"] and "row 4, column 4" in replies[-1]["text"]


def test_log_replays_identically(tmp_path):
    s = open_scenario("two-rewards:pit", seed=3, condition="justification")
    log = tmp_path / "g.mcap"
    with SessionRunner(s, log) as runner:
        runner.start()
        for t in [UserTurn.tick()] * 4 + [UserTurn.say("why?"), UserTurn.say("right"), UserTurn.say("what do you think I know?")]:
            runner.step(t)
    report = replay_log(log)
    assert report.identical, report.first_difference
    assert report.user_turns == 7


BASE = FIG32.read_text()


@pytest.mark.parametrize("edit,key", [
    (('"...S..."', '"...S..X"'), "map.rows"),
    (("at = [0, 6]", "at = [0, 0]"), "at"),
    (("at = [0, 6]", "at = [9, 9]"), "at"),
    (('lacks = "r2"', 'lacks = "r9"'), "player.lacks"),
    (("slip = 0.0", "slip = 1.0"), "dynamics.slip"),
    (("reward = 100.0", "reward = 100.0\nimagined = true\nterminal = true"), "terminal"),
    (("\n[costs]\n", "\n[costs]\nbogus = 1\n"), "costs.bogus"),
])
def test_loader_errors_name_the_key(edit, key):
    with pytest.raises(DomainError) as err:
        parse_two_rewards(BASE.replace(*edit), "bad.toml")
    assert "bad.toml" in str(err.value) and key in str(err.value)


def test_loader_error_gives_the_line():
    text = BASE.replace("slip = 0.0", "slip = 1.0")
    with pytest.raises(DomainError) as err:
        parse_two_rewards(text, "bad.toml")
    assert err.value.line == next(i for i, l in enumerate(text.splitlines(), 1) if l.startswith("slip"))


def test_once_over_the_control_conditions_offer_no_why_and_share_the_reason_questions():
    for module in (sudoku_questions, two_rewards_questions):
        assert set(REASON_QUESTIONS) - {"why"} <= set(module.HANDLED)
        assert set(module.HANDLED) - set(REASON_QUESTIONS) == {"thanks", "rules", "meaning", "where_goal"}
    for condition, key in (("none", "grid_session_over_observing"), ("control", "grid_session_over_observing"),
                           ("justification", "grid_session_over")):
        s, _ = run("two-rewards", condition, [UserTurn.tick()] * 40)
        assert s.finished
        over = coach(s.step(UserTurn.tick()))
        assert [d["template"].rsplit(".", 1)[0] for d in over] == [key]
        assert ("ask why" in over[0]["text"]) == (condition == "justification")
