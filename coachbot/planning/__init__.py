"""Planning: tabular MDPs, value and policy iteration, policies and rollouts. Pure numpy/scipy."""

from coachbot.planning.grid import ACTION_NAMES, GridMDP, grid_mdp, open_grid
from coachbot.planning.mdp import TabularMDP
from coachbot.planning.policy import boltzmann_policy, greedy_policy
from coachbot.planning.rollout import Rollout, expected_return, most_likely_rollout, sampled_rollout
from coachbot.planning.solve import Solution, evaluate_policy, policy_iteration, value_iteration

__all__ = [
    "ACTION_NAMES", "GridMDP", "Rollout", "Solution", "TabularMDP", "boltzmann_policy", "evaluate_policy",
    "expected_return", "greedy_policy", "grid_mdp", "most_likely_rollout", "open_grid", "policy_iteration", "sampled_rollout",
    "value_iteration",
]
