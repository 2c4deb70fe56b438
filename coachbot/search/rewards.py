"""The two MARS reward functions as tabular MDPs: the robots' (Eq. 5.1) and the human's (Eq. 5.2-5.5).

Both MDPs move on a 4-connected successor table ``succ[a, s]`` (a whole map or a window of it,
see :func:`coachbot.search.grid.SearchMap`); a move off the table's states stays put.

Robot, Eq. 5.1, on entering s'::

    R(s, a, s') = alpha * (0.5 - |0.5 - pmf(s')|) + beta * sum_n d_n(s') - 1

The first term pays for visiting uncertain cells (p near 0.5); ``d_n(s')`` is the Euclidean
distance from s' to the n-th other agent, divided by the map's diagonal so ``beta`` is unitless.
The other agents' positions are held where they are for the turn: each drone solves its own MDP
(the joint-action MDP of the thesis has S^N states and no planner could solve it at these sizes).
A drone assigned a segment weighs cells outside it by ``outside`` (0..1).

Human, with ``penalty = 1 - alpha_h * goals_left``: a move (exploration action) from s to s' has
the expected reward of Eq. 5.3, ``pmf(s') - penalty - beta_h * pmf(s)`` (the last term only when
the human actually moves: a bump into a wall costs only the penalty); the goal action (defuse,
dig) has that of Eq. 5.5, ``beta_h * pmf(s) - penalty``, and ends the MDP in an absorbing "done"
state, so a solution recommends the way to the next goal action and that action.

The game does not end at a goal action, so "done" stands for the rest of the game. We value it
as the step penalty paid for ever with nothing found, ``-penalty / (1 - gamma)`` (added to the
goal action's reward, discounted once). Without this the goal action would be an escape from
the step penalty, and the recommendation would be to dig where nothing can be (a settled square)
rather than walk to a promising one.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from coachbot.planning.mdp import TabularMDP
from coachbot.search.grid import MOVE_NAMES


@dataclass(frozen=True)
class RobotParams:
    """Eq. 5.1 hyper-parameters: ``alpha`` (uncertainty), ``beta`` (spread), ``gamma`` (discount)."""

    alpha: float = 10.0
    beta: float = 0.05
    gamma: float = 0.9


@dataclass(frozen=True)
class HumanParams:
    """Eq. 5.2-5.5 hyper-parameters: ``alpha`` (goals-left weight in the penalty), ``beta`` (goal reward)."""

    alpha: float = 0.05
    beta: float = 10.0
    gamma: float = 0.95


def robot_mdp(succ: np.ndarray, pmf: np.ndarray, params: RobotParams, *, spread: np.ndarray | None = None,
              weight: np.ndarray | None = None) -> TabularMDP:
    """The robot MDP of Eq. 5.1 over the states of ``succ`` (``[4, S]``).

    Args:
        succ: Successor table of the (sub)map.
        pmf: PMF of its states.
        params: Eq. 5.1 hyper-parameters.
        spread: Per-state sum of normalised distances to the other agents (default 0).
        weight: Per-state weight of the uncertainty term (segment assignment; default 1).

    Example:
        >>> import numpy as np
        >>> succ = np.array([[0, 1], [0, 1], [1, 1], [0, 0]])
        >>> mdp = robot_mdp(succ, np.array([0.0, 0.5]), RobotParams(alpha=2.0, beta=0.0))
        >>> float(mdp.rewards[2, 0, 0])  # east into the uncertain cell: 2 * 0.5 - 1
        0.0
    """
    p = np.asarray(pmf, dtype=float)
    enter = params.alpha * (0.5 - np.abs(0.5 - p))
    if weight is not None:
        enter = enter * weight
    if spread is not None:
        enter = enter + params.beta * spread
    enter = enter - 1.0
    n = succ.shape[1]
    ns = succ[:, :, None]
    rewards = enter[succ][:, :, None]
    return TabularMDP(ns, np.ones(ns.shape), rewards, np.zeros(n, dtype=bool), params.gamma, MOVE_NAMES)


def human_mdp(succ: np.ndarray, pmf: np.ndarray, goals_left: float, params: HumanParams,
              goal_action: str = "dig") -> TabularMDP:
    """The human recommendation MDP of Eq. 5.2-5.5: moves, the goal action, and a terminal "done" state.

    State ``S`` (one past the last map state) is "done"; the goal action leads there.

    Example:
        >>> import numpy as np
        >>> succ = np.array([[0, 1], [0, 1], [1, 1], [0, 0]])
        >>> mdp = human_mdp(succ, np.array([0.0, 0.5]), 1, HumanParams(alpha=0.5, beta=4.0))
        >>> round(float(mdp.rewards[4, 1, 0]), 6)  # dig where p = 0.5: 4 * 0.5 - 0.5, then 0.95 * (-0.5 / 0.05)
        -8.0
    """
    p = np.asarray(pmf, dtype=float)
    n = succ.shape[1]
    penalty = 1.0 - params.alpha * float(goals_left)
    done = n
    ns = np.empty((succ.shape[0] + 1, n + 1), dtype=np.int64)
    ns[:-1, :n] = succ
    ns[-1, :n] = done
    ns[:, done] = done
    r = np.zeros(ns.shape)
    moved = succ != np.arange(n)[None, :]
    # Eq. 5.3; a bump into a wall is not an exploration step: it neither finds nor leaves anything.
    r[:-1, :n] = (p[succ] - params.beta * p[None, :]) * moved - penalty
    r[-1, :n] = params.beta * p - penalty  # Eq. 5.5
    r[-1, :n] += params.gamma * (-penalty / (1.0 - params.gamma)) if params.gamma < 1.0 else 0.0
    terminal = np.zeros(n + 1, dtype=bool)
    terminal[done] = True
    names = (*MOVE_NAMES, goal_action)
    return TabularMDP(ns[:, :, None], np.ones(ns.shape + (1,)), r[:, :, None], terminal, params.gamma, names)


def spread_term(cells: np.ndarray, others: np.ndarray, diagonal: float) -> np.ndarray:
    """Sum over ``others`` (cells ``[N, 2]``) of the Euclidean distance to each of ``cells``, over ``diagonal``."""
    if len(others) == 0:
        return np.zeros(len(cells))
    d = cells[:, None, :].astype(float) - np.asarray(others, dtype=float)[None, :, :]
    return np.sqrt((d ** 2).sum(axis=2)).sum(axis=1) / max(diagonal, 1.0)
