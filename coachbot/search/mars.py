"""MARS, Algorithm 7: the drones' MDP (Eq. 5.1) and the human recommendation MDP (Eq. 5.2-5.5), re-solved each turn.

One turn of Algorithm 7 (lines 3-11) is driven by the caller (:mod:`coachbot.search.turn`):
each drone step re-solves the robot MDP on the current PMF (lines 3-6), then the human MDP is
solved on the updated PMF and rolled out from the human's state up to and including the next goal
action (lines 7-8). Both MDPs are solved by :func:`coachbot.planning.value_iteration`, vectorised
over states, warm-started from the previous turn's values (the PMF changes a little per turn, so
far fewer sweeps are needed than from zero).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from coachbot.planning.solve import value_iteration
from coachbot.search.grid import MOVE_NAMES
from coachbot.search.rewards import HumanParams, RobotParams, human_mdp, robot_mdp, spread_term
from coachbot.search.world import SearchWorld

GOAL = len(MOVE_NAMES)  # action index of the goal action in the human MDP


@dataclass(frozen=True)
class PlannerConfig:
    """Hyper-parameters shared by every planner (the domain file's ``[mars]``/``[hmars]`` tables)."""

    robot: RobotParams = field(default_factory=RobotParams)
    human: HumanParams = field(default_factory=HumanParams)
    outside: float = 0.2  # weight of the uncertainty term outside a drone's own segment
    tol: float = 1e-3  # value-iteration stopping tolerance (rewards are O(1))
    max_path: int = 400  # longest recommendation rolled out
    goal_action: str = "dig"
    # H-MARS (5.7)
    window: int = 6  # phase 1: hop radius of the local window
    human_threshold: float = 0.3  # phase 1 passes for the human if its local plan digs where pmf >= this
    robot_threshold: float = 0.15  # phase 1 passes for a drone if its window has uncertainty >= this
    # phase 2 (see coachbot.search.hmars): None derives the travel cost from the MDP's own rewards
    human_travel: float | None = None  # expected targets given up per hop (None: Eq. 5.2 penalty / beta)
    robot_travel: float | None = None  # None: mean uncertainty discounted by gamma per hop; else summed less this
    robot_human_gamma: float | None = None  # drones: region value discounted per hop from the human (None: human.gamma; 1: off)
    human_region_value: str = "best"  # a region's worth to the human: its "best" square's pmf, or the "sum"
    regions: int | None = None  # number of regions (default about sqrt(states), the 2-level optimum)
    horizon: int = 12  # limited-horizon A*: search radius in hops


@dataclass(frozen=True)
class Recommendation:
    """A k-step recommendation for the human: the path up to and including the next goal action.

    Attributes:
        path: States from the human's state; the last is where the goal action is recommended.
        actions: Action names along the path (moves, then the goal action if one was reached).
        goal: The state of the recommended goal action, or None if the rollout never reached one.
        value: The system's expected reward from the human's state, E_{pi*, s}(R_h).
        goal_prob: pmf at the goal state when recommended.
        policy: Greedy action per state of the human MDP (flat solutions only; None otherwise).
        values: V per state of the human MDP (flat solutions only).
        phase: Which H-MARS phase produced it (``flat`` for MARS, ``astar`` for the baseline).
    """

    path: tuple[int, ...]
    actions: tuple[str, ...]
    goal: int | None
    value: float
    goal_prob: float
    policy: np.ndarray | None = None
    values: np.ndarray | None = None
    phase: str = "flat"

    @property
    def next_action(self) -> str | None:
        return self.actions[0] if self.actions else None


def rollout_to_goal(succ: np.ndarray, policy: np.ndarray, start: int, max_len: int) -> tuple[list[int], list[int], bool]:
    """Follow ``policy`` (move indices, ``GOAL`` for the goal action) from ``start`` until the goal action.

    Returns (states, actions, reached_goal). Stops early at a repeated state (a policy that
    circles never reaches a goal; the path so far is the recommendation).

    Example:
        >>> import numpy as np
        >>> succ = np.array([[0, 1, 2], [0, 1, 2], [1, 2, 2], [0, 0, 1]])
        >>> rollout_to_goal(succ, np.array([2, 2, GOAL]), 0, 10)
        ([0, 1, 2], [2, 2, 4], True)
    """
    states, actions = [int(start)], []
    seen = {int(start)}
    s = int(start)
    for _ in range(max_len):
        a = int(policy[s])
        actions.append(a)
        if a == GOAL:
            return states, actions, True
        s = int(succ[a, s])
        if s in seen:
            actions.pop()
            break
        seen.add(s)
        states.append(s)
    return states, actions, False


def make_recommendation(world: SearchWorld, succ: np.ndarray, local_states: np.ndarray | None, policy: np.ndarray,
                        values: np.ndarray, start_local: int, cfg: PlannerConfig, phase: str,
                        keep_policy: bool = False) -> Recommendation:
    """Roll a (possibly windowed) human policy out and map it back to map states."""
    local, acts, reached = rollout_to_goal(succ, policy, start_local, cfg.max_path)
    if not acts:  # the policy only bumps here (every option ties): recommend the goal action in place
        acts, reached = [GOAL], True
    to_map = (lambda s: int(s)) if local_states is None else (lambda s: int(local_states[s]))
    path = tuple(to_map(s) for s in local)
    goal = path[-1] if reached else None
    names = tuple(cfg.goal_action if a == GOAL else MOVE_NAMES[a] for a in acts)
    gp = float(world.pmf[goal]) if goal is not None else 0.0
    return Recommendation(path, names, goal, float(values[start_local]), gp,
                          policy if keep_policy else None, values if keep_policy else None, phase)


class FlatMARS:
    """MARS over the whole map (Algorithm 7), one vectorised value iteration per drone step and per turn."""

    name = "mars"

    def __init__(self, cfg: PlannerConfig | None = None):
        self.cfg = cfg or PlannerConfig()
        self._robot_values: dict[int, np.ndarray] = {}
        self._human_values: np.ndarray | None = None

    def drone_move(self, world: SearchWorld, i: int) -> int:
        """Lines 3-4: solve M_R on the current PMF for drone ``i`` and return its greedy move."""
        cfg = self.cfg
        m = world.map
        h, w = m.shape
        spread = spread_term(m.cells, world.others_cells(i), float(np.hypot(h, w)))
        mdp = robot_mdp(m.succ, world.pmf, cfg.robot, spread=spread, weight=world.segment_weight(i, cfg.outside))
        sol = value_iteration(mdp, tol=cfg.tol, initial=self._robot_values.get(i))
        self._robot_values[i] = sol.values
        return int(sol.policy[world.drones[i]])

    def recommend(self, world: SearchWorld) -> Recommendation:
        """Lines 7-8: solve M_H on the current PMF and roll it out up to and including the next goal action."""
        cfg = self.cfg
        mdp = human_mdp(world.map.succ, world.pmf, world.goals_left, cfg.human, cfg.goal_action)
        sol = value_iteration(mdp, tol=cfg.tol, initial=self._human_values)
        self._human_values = sol.values
        return make_recommendation(world, world.map.succ, None, sol.policy, sol.values, world.human, cfg, "flat",
                                   keep_policy=True)
