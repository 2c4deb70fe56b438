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
            planner = HMARS(PlannerConfig(window=1, regions=4))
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
