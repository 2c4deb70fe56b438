"""H-MARS phase 2 (5.7.2): regions valued in the agents' own MDP terms (coachbot.search.hmars)."""

from __future__ import annotations

import numpy as np

from coachbot.search.grid import SearchMap
from coachbot.search.hmars import HMARS, human_travel
from coachbot.search.mars import PlannerConfig
from coachbot.search.rewards import HumanParams
from coachbot.search.world import SearchWorld, Sensor


def _line(pmf):
    m = SearchMap(np.ones((1, len(pmf)), bool))
    return SearchWorld(m, np.zeros(len(pmf), bool), np.asarray(pmf, float), 0, [0], Sensor(0.05, 0.05), 5)


def _confirmed_square_vs_diffuse_mass():
    # 40 squares in 4 regions of 10; the human at 0. Square 12 is nearly certain; regions 20-39
    # hold more summed PMF (0.2 per square) that only one blind dig per square could collect.
    pmf = np.full(40, 0.01)
    pmf[12] = 0.9
    pmf[20:] = 0.2
    return _line(pmf)


def test_human_phase2_goes_for_the_best_dig_not_the_summed_mass():
    world = _confirmed_square_vs_diffuse_mass()
    cfg = PlannerConfig(human=HumanParams(alpha=0.02, beta=20.0), window=4, regions=4)
    rec = HMARS(cfg).recommend(world)
    assert rec.phase == "travel" and rec.goal == 12 and rec.actions[-1] == "dig"
    # the summed-mass score with a fixed cost per hop is lured to the diffuse regions instead
    old = HMARS(PlannerConfig(human=cfg.human, window=4, regions=4, human_travel=0.02, human_region_value="sum"))
    assert old.recommend(world).goal != 12


def test_human_travel_cost_is_the_mdp_step_penalty_over_the_goal_reward():
    cfg = PlannerConfig(human=HumanParams(alpha=0.05, beta=10.0))
    assert abs(human_travel(cfg, 4) - 0.08) < 1e-12  # (1 - 0.05 * 4) / 10
    assert human_travel(cfg, 30) == 0.0  # a negative penalty (moves pay) makes travel free
    assert human_travel(PlannerConfig(human_travel=0.3), 4) == 0.3


def test_drone_phase2_leaves_a_searched_region_and_stays_in_a_fresh_one_at_any_size():
    # the drone at the edge of its region, half of it read empty, a fresh region next door: it
    # leaves on a small map and on a map ten times larger alike (a summed score less a fixed cost
    # per hop compares 10-square sums on one and 100-square sums on the other); in a fresh region
    # it searches where it is (phase 3). 10 hops away, a half-searched region is still worth more.
    for n in (40, 400):
        for searched, phase in ((True, "travel"), (False, "region")):
            pmf = np.full(n, 0.01)
            if searched:
                pmf[: n // 4 : 2] = 0.0005
            world = _line(pmf)
            world.human = n - 1
            world.drones = [n // 4 - 1]
            planner = HMARS(PlannerConfig(window=1, regions=4, robot_human_gamma=1.0))
            move = planner.drone_move(world, 0)
            assert planner.last_phase[0] == phase, (n, searched)
            if searched:
                assert move == 2  # east, into the fresh region
            world.drones = [0]
            planner.drone_move(world, 0)
            assert planner.last_phase[0] == "region"


def test_unknown_region_value_is_refused():
    import pytest

    with pytest.raises(ValueError, match="human_region_value"):
        HMARS(PlannerConfig(human_region_value="mean"))


def test_drone_phase2_searches_where_the_human_can_still_dig():
    # 50 squares in 5 regions of 10; the drone's region (20-29) is read empty. The fresh region to
    # the west is one hop nearer the drone, the one to the east ten hops nearer the human: a reading
    # is worth what the human can still dig of it, so the drone goes east (with the human term off,
    # robot_human_gamma=1, it takes the nearer region, west).
    pmf = np.full(50, 0.01)
    pmf[20:30] = 0.0005
    world = _line(pmf)
    world.human, world.drones = 49, [24]
    for near, move in ((None, 2), (1.0, 3)):
        planner = HMARS(PlannerConfig(window=1, regions=5, robot_human_gamma=near))
        assert planner.drone_move(world, 0) == move, near
        assert planner.last_phase[0] == "travel"


def test_seeded_sensor_gives_each_square_and_visit_the_same_reading_in_any_order():
    from coachbot.search.world import SeededSensor

    rng = np.random.default_rng(0)  # unused by the seeded sensor: the readings do not depend on it
    a, b = SeededSensor(0.3, 0.2, (7,)), SeededSensor(0.3, 0.2, (7,))
    first = [a.read_at(s, s % 2 == 0, rng) for s in range(200) for _ in range(3)]
    for s in reversed(range(200)):  # another visiting order, same k-th reading per square
        for k in range(3):
            assert b.read_at(s, s % 2 == 0, rng) == first[3 * s + k]
    empty = [r for i, r in enumerate(first) if (i // 3) % 2 == 1]
    full = [r for i, r in enumerate(first) if (i // 3) % 2 == 0]
    assert 0.2 < np.mean(empty) < 0.4 and 0.1 < 1 - np.mean(full) < 0.3
    assert first != [SeededSensor(0.3, 0.2, (8,)).read_at(s, s % 2 == 0, rng) for s in range(200) for _ in range(3)]


def test_task_world_is_the_same_task_for_every_planner():
    from coachbot.search.episode import EpisodeSettings, task_world

    s = EpisodeSettings()
    w1, w2, other = task_world(600, 3, s), task_world(600, 3, s), task_world(600, 4, s)
    assert np.array_equal(w1.map.passable, w2.map.passable) and np.array_equal(w1.targets, w2.targets)
    assert not np.array_equal(w1.targets, other.targets) or not np.array_equal(w1.map.passable, other.map.passable)
    assert w1.sensor.seed == w2.sensor.seed != other.sensor.seed


def test_drone_phase2_looks_past_its_search_horizon_when_nothing_nearer_is_worth_more():
    # 200 squares in 10 regions; everything within Eq. 5.1's horizon (gamma 0.9: 66 hops) is settled,
    # only the last region is fresh: the bounded search finds nothing worth the bound and redoes the
    # search over the whole map, so the drone still heads east, 180 hops, to the fresh region.
    pmf = np.zeros(200)
    pmf[180:] = 0.01
    world = _line(pmf)
    world.human = 199
    planner = HMARS(PlannerConfig(window=1, regions=10))
    assert planner.drone_move(world, 0) == 2 and planner.last_phase[0] == "travel"


def test_bench_rows_pair_hmars_with_flat_task_by_task():
    from coachbot.bench.mars import _paired, _row
    from coachbot.search.episode import EpisodeResult

    flat = [EpisodeResult("mars", 1000, 10, f, 60, [0.1, 0.2]) for f in (2, 3, 1)]
    mine = [EpisodeResult("hmars", 1000, 10, f, 60, [0.05, 0.3]) for f in (3, 3, 0)]
    row = _row("hmars", mine)
    assert row["found"] == 2.0 and row["found_sd"] == round(float(np.std([3, 3, 0], ddof=1)), 2)
    assert row["seconds"] == 0.175 and row["max_seconds"] == 0.3 and row["turns"] == 180
    _paired(row, mine, flat)
    assert row["vs_flat"] == "1/1/1" and row["diff"] == 0.0 and row["diff_sd"] == 1.0


def test_human_phase2_bounded_search_chooses_as_the_whole_map_would():
    """The human's phase 2 stops its search once no farther region can win (or, with free travel,
    once the best one is reached): every recommendation of an episode is the one a search over the
    whole map gives, and the bound did cut the search."""
    from coachbot.bench.hmars_human import compare

    row = compare(3000, steps=40)
    assert row["same_decisions"] and row["turns"] == 40 and row["bounded_searches_cut"] > 0
