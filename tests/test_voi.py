"""Value of information (Eq. 6.1-6.5), the four counterfactual justifications and the chooser."""

from __future__ import annotations

import math

import numpy as np
import pytest

from coachbot.explain.justify import ChooserParams, Competence, build, choose, expected_targets, moves_per_target
from coachbot.explain.voi import VOIParams, assess, path_mismatch, reward_mismatch, value_of_justification


def test_eq_6_1_to_6_5_on_a_tiny_hand_example():
    # Human at (0, 0). Old path: (0,0) (1,0) (2,0). New path: (0,0) (0,1) (0,2).
    old = np.array([[0, 0], [1, 0], [2, 0]])
    new = np.array([[0, 0], [0, 1], [0, 2]])
    human = np.array([0, 0])
    # Eq. 6.1
    d = reward_mismatch(7.5, 4.0)
    assert d == pytest.approx(3.5)
    # Eq. 6.5: XOR = {(1,0), (2,0), (0,1), (0,2)} at distances 1, 2, 1, 2; discount 0.5
    t = path_mismatch(new, old, human, 0.5)
    assert t == pytest.approx(0.5 + 0.25 + 0.5 + 0.25)
    # Eq. 6.3 with alpha=1, beta=2, gamma=0.5, kappa=1: max(3.5, 3.0, 1.75 + 1.5) = 3.5
    p = VOIParams(alpha=1.0, beta=2.0, gamma=0.5, kappa=1.0, cost=3.4, discount=0.5)
    assert value_of_justification(d, t, p) == pytest.approx(3.5)
    # Eq. 6.4: 3.5 - 3.4 > 0 -> justify; with cost 3.5 -> not
    a = assess(7.5, 4.0, new, old, human, 1, p)
    assert a.justify and a.voi and a.reason == "voi_above_cost"
    b = assess(7.5, 4.0, new, old, human, 1, VOIParams(alpha=1.0, beta=2.0, gamma=0.5, kappa=1.0, cost=3.5,
                                                       discount=0.5))
    assert not b.justify and b.reason == "voi_below_cost"


def test_the_combined_filter_can_win():
    p = VOIParams(alpha=1.0, beta=1.0, gamma=1.0, kappa=1.0)
    assert value_of_justification(1.0, 1.0, p) == pytest.approx(2.0)


def test_same_paths_have_no_mismatch_and_off_path_squares_count_by_distance():
    path = np.array([[3, 3], [3, 4]])
    assert path_mismatch(path, path, np.array([3, 3]), 0.8) == 0.0
    near = path_mismatch(np.array([[0, 1]]), np.zeros((0, 2)), np.array([0, 0]), 0.8)
    far = path_mismatch(np.array([[0, 5]]), np.zeros((0, 2)), np.array([0, 0]), 0.8)
    assert near == pytest.approx(0.8) and far == pytest.approx(0.8 ** 5) and near > far


@pytest.mark.parametrize("timing,turns", [("always", 21), ("every", 5)])
def test_fixed_strategies(timing, turns):
    p = VOIParams(timing=timing, every=4, cost=1e9)
    z = np.array([[0, 0]])
    count = sum(assess(0.0, 0.0, z, z, z[0], turn, p).justify for turn in range(1, 22))
    assert count == turns


def test_bad_voi_parameters():
    with pytest.raises(ValueError, match="timing"):
        VOIParams(timing="often")
    with pytest.raises(ValueError, match="every"):
        VOIParams(every=0)


def test_policy_counterfactuals():
    assert expected_targets(2, 0.5, 5, 25, 0.2) == pytest.approx(2 + 0.5 + 20 * 0.1 * 0.8)
    assert expected_targets(2, 0.5, 5, 25, 0.2, goals_left=1) == pytest.approx(3.0)
    assert moves_per_target(0.25, 3) == pytest.approx(12.0)
    assert math.isinf(moves_per_target(0.0, 3))


def test_build_each_type():
    common = dict(old_path=[(0, 0), (1, 0)], new_path=[(0, 0), (0, 1), (0, 2)], old_goal=(1, 0), new_goal=(0, 2),
                  old_goal_then=0.6, old_goal_now=0.1, new_goal_then=0.2, new_goal_now=0.8, found=1,
                  turns_left=10, mean_entropy=0.5, goals_left=5)
    g = build("global_policy", **common)
    assert g.numbers["new"] > g.numbers["old"]
    lp = build("local_policy", **common)
    assert lp.numbers == {"new": pytest.approx(3 / 0.8), "old": pytest.approx(2 / 0.1)}
    ge = build("global_environment", **common)
    assert ge.numbers == {"old_then": 0.6, "old_now": 0.1, "new_then": 0.2, "new_now": 0.8} and ge.show_heatmaps
    le = build("local_environment", **common)
    assert le.numbers == ge.numbers and not le.show_heatmaps
    with pytest.raises(ValueError):
        build("vibes", **common)


def test_competence_based_chooser():
    p = ChooserParams(threshold=2.0, prior_hits=1, prior_misses=1)
    c = Competence()
    assert c.hit_rate(p) == pytest.approx(0.5)
    # unguided digs hit 10% of the time: the coach's 50% prior is 5x better -> policy-based
    assert choose(c.ratio(p, 0.1), p) == "global_policy"
    # after 1 hit and 8 misses: (1+1)/(9+2) = 0.18, 1.8x the baseline -> environment-based
    for hit in [True] + [False] * 8:
        c = c.record(hit)
    assert c.hit_rate(p) == pytest.approx(2 / 11)
    assert choose(c.ratio(p, 0.1), p) == "global_environment"
    assert choose(c.ratio(p, 0.1), ChooserParams(scope="local")) == "local_environment"
    assert math.isinf(c.ratio(p, 0.0))
