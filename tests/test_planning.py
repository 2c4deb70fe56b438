"""Golden tests of the planning layer on MDPs small enough to solve by hand."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from coachbot.planning import (
    TabularMDP, boltzmann_policy, evaluate_policy, greedy_policy, grid_mdp, most_likely_rollout,
    open_grid, policy_iteration, sampled_rollout, value_iteration,
)


def two_state_chain(gamma=0.9):
    """s0 --go--> s1 (terminal) with reward 5; s0 --wait--> s0 with reward 1."""
    ns = np.array([[[1], [1]], [[0], [1]]])  # [A=2 (go, wait), S=2, K=1]
    p = np.ones((2, 2, 1))
    r = np.array([[[5.0], [0.0]], [[1.0], [0.0]]])
    return TabularMDP(ns, p, r, np.array([False, True]), gamma, ("go", "wait"))


def test_two_state_chain_by_hand():
    # V(s0) = max(5, 1 + 0.9 V(s0)) = max(5, 10) = 10: waiting forever is worth 1 / (1 - 0.9).
    sol = value_iteration(two_state_chain(), tol=1e-10)
    assert_allclose(sol.values, [10.0, 0.0], atol=1e-8)
    assert sol.policy[0] == 1
    # With gamma 0.5 waiting is worth 2 < 5, so go.
    sol = value_iteration(two_state_chain(0.5), tol=1e-10)
    assert_allclose(sol.values, [5.0, 0.0], atol=1e-8)
    assert sol.policy[0] == 0


def test_stochastic_corridor_by_hand():
    # Three cells in a row, the right one a terminal goal worth +10 to enter, -1 per step, slip 0.2.
    # From the middle cell moving east: 0.8 reaches the goal (reward 9), 0.05 each for north/south/stay
    # (stays, reward -1, blocked) and 0.05 west (to cell 0, reward -1).
    g = grid_mdp(np.ones((1, 3), bool), enter_reward=np.array([[0, 0, 10.0]]),
                 terminal=np.array([[False, False, True]]), step_reward=-1.0, slip=0.2, gamma=1.0)
    sol = value_iteration(g.mdp, tol=1e-12)
    v0, v1 = sol.values[0], sol.values[1]
    # Bellman equations for the greedy (east) policy, solved by hand:
    #   v1 = 0.8*9 + 0.15*(-1 + v1) + 0.05*(-1 + v0)
    #   v0 = 0.8*(-1 + v1) + 0.2*(-1 + v0)      (every non-east move from cell 0 stays put)
    # => v0 = v1 - 1.25; v1 = (7.2 - 0.15 - 0.05 - 0.0625) / 0.8
    v1_hand = (7.2 - 0.15 - 0.05 - 0.05 * 1.25) / 0.8
    assert_allclose([v0, v1], [v1_hand - 1.25, v1_hand], atol=1e-9)
    assert [g.mdp.action_names[a] for a in sol.policy[:2]] == ["east", "east"]


def test_policy_iteration_matches_value_iteration():
    g = open_grid(400, slip=0.15)
    vi = value_iteration(g.mdp, tol=1e-10)
    pi = policy_iteration(g.mdp)
    assert pi.converged
    assert_allclose(pi.values, vi.values, atol=1e-6)
    assert_allclose(evaluate_policy(g.mdp, pi.policy), pi.values, atol=1e-9)


def test_policy_iteration_does_not_flip_on_ties():
    # Two identical actions: PI must converge immediately rather than alternate.
    ns = np.array([[[1], [1]], [[1], [1]]])
    mdp = TabularMDP(ns, np.ones((2, 2, 1)), np.array([[[1.0], [0.0]], [[1.0], [0.0]]]),
                     np.array([False, True]), 0.9, ("a", "b"))
    sol = policy_iteration(mdp)
    assert sol.converged and sol.iterations == 1


def test_transition_matrix_rows_sum_to_one():
    g = open_grid(100, slip=0.15)
    for a in range(g.mdp.n_actions):
        p = g.mdp.transition_matrix(a)
        assert_allclose(np.asarray(p.sum(axis=1)).ravel(), 1.0)


def test_invalid_mdp_is_rejected():
    ns = np.array([[[1], [1]]])
    with pytest.raises(ValueError, match="sum to"):
        TabularMDP(ns, np.full((1, 2, 1), 0.5), np.zeros((1, 2, 1)), np.array([False, True]), 0.9, ("go",))
    with pytest.raises(ValueError, match="gamma"):
        TabularMDP(ns, np.ones((1, 2, 1)), np.zeros((1, 2, 1)), np.array([False, True]), 0.0, ("go",))


def test_greedy_and_boltzmann():
    q = np.array([[1.0, 0.0], [1.0, 2.0]])  # [A, S]
    assert greedy_policy(q).tolist() == [0, 1]  # tie goes to the lowest index
    pi = boltzmann_policy(q, beta=1.0)
    assert_allclose(pi[0], [0.5, 0.5])
    assert_allclose(pi[1], [np.exp(0) / (np.exp(0) + np.exp(2)), np.exp(2) / (np.exp(0) + np.exp(2))])
    assert_allclose(boltzmann_policy(q * 1000, beta=10.0).sum(axis=1), 1.0)  # stable for large Q
    assert_allclose(boltzmann_policy(q, beta=0.0), 0.5)


def test_most_likely_rollout_follows_the_plan():
    g = grid_mdp(np.ones((1, 4), bool), enter_reward=np.array([[0, 0, 0, 10.0]]),
                 terminal=np.array([[False, False, False, True]]), slip=0.15)
    sol = value_iteration(g.mdp)
    ro = most_likely_rollout(g.mdp, sol.policy, 0)
    assert ro.states == (0, 1, 2, 3)
    assert ro.terminated
    assert ro.rewards == (-1.0, -1.0, 9.0)
    assert ro.total == 7.0


def test_sampled_rollout_is_deterministic_per_generator():
    g = open_grid(100, slip=0.15)
    sol = value_iteration(g.mdp)
    a = sampled_rollout(g.mdp, sol.policy, 0, np.random.default_rng(3))
    b = sampled_rollout(g.mdp, sol.policy, 0, np.random.default_rng(3))
    assert a == b
    assert a.terminated
    # A stochastic policy is sampled too.
    pi = boltzmann_policy(sol.q, 0.5)
    c = sampled_rollout(g.mdp, pi, 0, np.random.default_rng(4), max_steps=20)
    assert len(c.actions) <= 20


def test_walls_block_moves():
    passable = np.array([[True, False, True]])
    g = grid_mdp(passable)
    assert g.mdp.n_states == 2
    east = g.mdp.action_names.index("east")
    assert g.mdp.next_states[east, g.state_of((0, 0)), 0] == g.state_of((0, 0))
    with pytest.raises(ValueError, match="wall"):
        g.state_of((0, 1))
