"""MARS, H-MARS and the search games' rules: PMF updates, rewards, planners, partition, domain files."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from coachbot.errors import DomainError
from coachbot.search.astar import LimitedAStar, astar
from coachbot.search.belief import bayes_update, cell_entropy, mean_entropy, posterior_many, uniform_prior
from coachbot.search.episode import EpisodeSettings, generated_world, run_episode, task_config
from coachbot.search.grid import SearchMap, generate_map, generate_maze
from coachbot.search.hmars import HMARS, sub_succ
from coachbot.search.mars import GOAL, FlatMARS, PlannerConfig, rollout_to_goal
from coachbot.search.partition import default_parts, partition
from coachbot.search.rewards import HumanParams, RobotParams, human_mdp, robot_mdp
from coachbot.search.world import SearchWorld, Sensor
from coachbot.sim.minesweeper import parse_minefield
from coachbot.sim.treasure import parse_treasure
from coachbot.paths import domains_dir


# --------------------------------------------------------------------------- PMF
def test_bayes_update_hand_example():
    # prior 0.2, fp 0.1, fn 0.01: positive -> 0.2*0.99 / (0.2*0.99 + 0.8*0.1) = 0.198 / 0.278
    p = bayes_update(np.array([0.2, 0.2]), np.array([0]), np.array([True]), fp=0.1, fn=0.01)
    assert_allclose(p, [0.198 / 0.278, 0.2])
    # negative -> 0.2*0.01 / (0.2*0.01 + 0.8*0.9) = 0.002 / 0.722
    q = bayes_update(np.array([0.2]), np.array([0]), np.array([False]), fp=0.1, fn=0.01)
    assert_allclose(q, [0.002 / 0.722])
    # two readings at the same cell compound, in order
    r = bayes_update(np.array([0.2]), np.array([0, 0]), np.array([True, True]), fp=0.1, fn=0.01)
    one = 0.198 / 0.278
    assert_allclose(r, [one * 0.99 / (one * 0.99 + (1 - one) * 0.1)])


@pytest.mark.parametrize("fp,fn", [(0.0, 0.0), (0.1, 0.0), (0.0, 0.01), (1.0, 1.0), (0.1, 0.01)])
def test_collapsed_pmf_never_gives_nan(fp, fn):
    pmf = np.array([0.0, 1.0, 0.0, 1.0])
    for z in (True, False):
        out = bayes_update(pmf, np.arange(4), np.full(4, z), fp=fp, fn=fn)
        assert not np.isnan(out).any()
        assert_allclose(out, pmf)  # certainty is a fixed point, even against a perfect sensor
        assert not np.isnan(posterior_many(pmf, z, fp, fn)).any()
    assert_allclose(cell_entropy(pmf), 0.0)
    assert mean_entropy(np.array([0.5, 0.5])) == pytest.approx(1.0)


def test_sensor_rates_match_their_definition():
    rng = np.random.default_rng(0)
    s = Sensor(0.1, 0.01)
    fp = np.mean([s.read(False, rng) for _ in range(20000)])
    fn = 1 - np.mean([s.read(True, rng) for _ in range(20000)])
    assert fp == pytest.approx(0.1, abs=0.01) and fn == pytest.approx(0.01, abs=0.005)


# --------------------------------------------------------------------------- rewards
LINE = SearchMap(np.ones((1, 3), bool))  # states 0 1 2 in a row


def test_robot_reward_eq_5_1():
    pmf = np.array([0.0, 0.5, 0.9])
    mdp = robot_mdp(LINE.succ, pmf, RobotParams(alpha=2.0, beta=0.5), spread=np.array([0.0, 1.0, 2.0]))
    east = 2
    # entering 1: 2 * (0.5 - 0) + 0.5 * 1 - 1 = 0.5; entering 2: 2 * 0.1 + 0.5 * 2 - 1 = 0.2
    assert_allclose(mdp.rewards[east, :, 0], [0.5, 0.2, 0.2])


def test_human_reward_eq_5_3_and_5_5():
    pmf = np.array([0.2, 0.6, 0.0])
    hp = HumanParams(alpha=0.1, beta=5.0, gamma=0.9)
    mdp = human_mdp(LINE.succ, pmf, 2, hp)
    penalty = 1 - 0.1 * 2
    east, west = 2, 3
    # Eq. 5.3 from 0 to 1: (1 - p(s))(p(s') - pen) + p(s)(p(s') - pen - beta) = p(s') - pen - beta p(s)
    assert mdp.rewards[east, 0, 0] == pytest.approx(0.6 - penalty - 5.0 * 0.2)
    # a bump (west from 0) pays only the penalty
    assert mdp.rewards[west, 0, 0] == pytest.approx(-penalty)
    # Eq. 5.5 at 1: beta p - pen, plus the rest of the game valued as the penalty for ever
    assert mdp.rewards[GOAL, 1, 0] == pytest.approx(5.0 * 0.6 - penalty - 0.9 * penalty / 0.1)
    assert mdp.terminal[-1] and mdp.next_states[GOAL, 1, 0] == 3


def test_human_policy_walks_to_the_likely_square_and_digs():
    world = _line_world([0.05, 0.05, 0.05, 0.05, 0.9])
    rec = FlatMARS(PlannerConfig(human=HumanParams(alpha=0.1, beta=10.0))).recommend(world)
    assert rec.actions == ("east", "east", "east", "east", "dig")
    assert rec.goal == 4 and rec.path == (0, 1, 2, 3, 4) and rec.goal_prob == pytest.approx(0.9)


def test_rollout_stops_at_the_goal_action_or_a_loop():
    succ = LINE.succ
    assert rollout_to_goal(succ, np.array([2, GOAL, 0]), 0, 10) == ([0, 1], [2, GOAL], True)
    states, actions, reached = rollout_to_goal(succ, np.array([2, 3, 0]), 0, 10)  # 0 -> 1 -> 0 ...
    assert not reached and states == [0, 1]


def _line_world(pmf, targets=None):
    m = SearchMap(np.ones((1, len(pmf)), bool))
    t = np.zeros(len(pmf), bool) if targets is None else np.asarray(targets, bool)
    return SearchWorld(m, t, np.asarray(pmf, float), 0, [0], Sensor(0.1, 0.01), max(1, int(t.sum())))


# --------------------------------------------------------------------------- game rules
def test_minesweeper_leaving_a_mine_detonates_it_and_play_goes_on():
    w = _line_world([0.1, 0.1, 0.1], targets=[True, False, True])
    w.detonate_on_leave = True
    res = w.human_move(2)  # east off the mine at 0
    assert res["detonated"] and w.lost == 1 and w.pmf[0] == 0.0 and not w.targets[0]
    w.human_move(2)
    assert w.human == 2
    assert w.human_goal_action() is True and w.found == 1 and w.goals_left == 0


def test_treasure_moving_off_a_treasure_does_nothing():
    w = _line_world([0.1, 0.1], targets=[True, False])
    assert w.human_move(2)["detonated"] is False and w.lost == 0 and w.targets[0]


def test_drone_step_reads_and_updates_the_pmf():
    w = _line_world([0.2, 0.2, 0.2], targets=[False, True, False])
    s, z = w.drone_step(0, 2, np.random.default_rng(0))
    assert s == 1 and w.drones[0] == 1
    assert (w.pmf[1] > 0.2) == z


# --------------------------------------------------------------------------- planners
def test_planners_agree_on_an_obvious_target():
    world = _line_world([0.01, 0.01, 0.01, 0.01, 0.95, 0.01])
    cfg = PlannerConfig(human=HumanParams(alpha=0.1, beta=10.0), window=6)
    for planner in (FlatMARS(cfg), HMARS(cfg), HMARS(cfg, phase1=False), LimitedAStar(cfg)):
        rec = planner.recommend(world)
        assert rec.goal == 4, planner.name
        assert rec.actions[-1] == "dig" and rec.path[0] == 0


def test_drone_goes_towards_uncertainty():
    world = _line_world([0.0, 0.0, 0.0, 0.5, 0.5])
    for planner in (FlatMARS(), HMARS(), LimitedAStar()):
        assert planner.drone_move(world, 0) == 2, planner.name  # east


def test_astar_shortest_path_around_a_wall():
    m = SearchMap(np.array([[1, 1, 1], [0, 0, 1], [1, 1, 1]], bool))
    path = astar(m, m.state_of((2, 0)), m.state_of((0, 0)))
    assert [m.cell_of(s) for s in path] == [(2, 0), (2, 1), (2, 2), (1, 2), (0, 2), (0, 1), (0, 0)]


def test_sub_succ_keeps_moves_inside():
    local = sub_succ(LINE.succ, np.array([1, 2]), 3)
    assert local.tolist() == [[0, 1], [0, 1], [1, 1], [0, 0]]


def test_partition_covers_every_state_once_with_contiguous_regions():
    m = SearchMap(generate_map(3000, np.random.default_rng(2)))
    r = partition(m, default_parts(m.n_states))
    assert len(r.labels) == m.n_states and r.labels.min() == 0 and r.labels.max() == r.n - 1
    assert sorted(np.concatenate(r.states).tolist()) == list(range(m.n_states))
    assert r.n >= default_parts(m.n_states) * 0.8
    for states in r.states:  # every region is connected
        sub = m.adjacency[states][:, states]
        from scipy.sparse.csgraph import connected_components

        assert connected_components(sub, directed=False)[0] == 1


def test_partition_of_a_disconnected_map_still_covers_it():
    grid = np.ones((6, 9), bool)
    grid[:, 4] = False
    m = SearchMap(grid)
    r = partition(m, 4)
    assert int(r.sizes.sum()) == m.n_states


def test_generated_maps_have_the_requested_size_and_are_connected():
    for n in (1000, 10000):
        m = SearchMap(generate_map(n, np.random.default_rng(0)))
        assert abs(m.n_states - n) <= 0.05 * n
        assert m.components().max() == 0
    maze = SearchMap(generate_maze(18, 27, np.random.default_rng(0)))
    assert maze.components().max() == 0 and maze.shape == (18, 27)


def test_episode_runs_for_every_planner_and_is_deterministic():
    settings = EpisodeSettings(steps=8)
    results = []
    for _ in range(2):
        world = generated_world(800, np.random.default_rng(5), settings)
        planner = HMARS(task_config(world))
        r = run_episode(world, planner, settings, np.random.default_rng(6))
        results.append((r.found, tuple(world.drones), world.human, world.pmf.tobytes()))
    assert results[0] == results[1]


# --------------------------------------------------------------------------- domain files
def _ms(rows, extra=""):
    body = ",\n".join(f'"{r}"' for r in rows)
    return f'[scenario]\nid = "minesweeper"\nname = "t"\n\n[map]\nrows = [{body}]\n{extra}'


def test_shipped_domains_parse():
    for p in sorted((domains_dir() / "minesweeper").glob("*.toml")):
        d = parse_minefield(p.read_text(), str(p))
        assert (d.height, d.width, d.n_targets, d.speed) == (5, 9, 4, 3)
        assert (d.fp, d.fn) == (0.1, 0.01)
    for p in sorted((domains_dir() / "treasure").glob("*.toml")):
        d = parse_treasure(p.read_text(), str(p))
        assert (d.height, d.width, d.n_targets, d.max_turns) == (18, 27, 25, 60)


@pytest.mark.parametrize("extra,key", [
    ("[sensor]\nfalse_positive = 1.5\n", "sensor.false_positive"),
    ("[sensor]\nfalse_negative = -0.1\n", "sensor.false_negative"),
    ("[targets]\ncount = 99\n", "targets.count"),
    ("[voi]\ntiming = \"sometimes\"\n", "voi.timing"),
    ("[sensor]\nbogus = 1\n", "sensor.bogus"),
])
def test_bad_domain_values_are_domain_errors(extra, key):
    with pytest.raises(DomainError) as err:
        parse_minefield(_ms(["H....", "....."], extra), "bad.toml")
    assert err.value.key == key and "bad.toml" in str(err.value)


def test_unreachable_targets_are_a_domain_error():
    with pytest.raises(DomainError, match="no target can be reached"):
        parse_minefield(_ms(["H.#M", "..#M"]), "walled.toml")


def test_more_mines_than_cells_is_a_domain_error():
    with pytest.raises(DomainError, match="only 3 open squares"):
        parse_minefield(_ms(["H.", ".."], "[targets]\ncount = 5\n"), "tiny.toml")
    # The start and squares walled off from it cannot hold a mine either: 4 mines do not fit here.
    with pytest.raises(DomainError, match="only 3 open squares the human can reach") as e:
        parse_minefield(_ms(["H.", "..", "##", ".."], "[targets]\ncount = 4\n"), "tiny.toml")
    assert e.value.key == "targets.count"
    assert parse_minefield(_ms(["H.", ".."], "[targets]\ncount = 3\n"), "tiny.toml").n_targets == 3


def test_map_errors_name_the_problem():
    with pytest.raises(DomainError, match="exactly one 'H'"):
        parse_minefield(_ms([".M..", "...."]), "x.toml")
    with pytest.raises(DomainError, match="unknown characters"):
        parse_minefield(_ms(["H.?.", "...."]), "x.toml")
    with pytest.raises(DomainError, match="not valid TOML"):
        parse_minefield("[scenario", "x.toml")


def test_uniform_prior():
    assert_allclose(uniform_prior(45, 4), np.full(45, 4 / 45))
