"""Value iteration and policy iteration over a :class:`TabularMDP`, vectorised over states."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from coachbot.planning.mdp import TabularMDP


@dataclass(frozen=True, eq=False)
class Solution:
    """The result of solving an MDP.

    Attributes:
        values: V[s].
        q: Q[a, s].
        policy: The greedy action per state (lowest index on ties).
        iterations: Sweeps (value iteration) or improvement steps (policy iteration).
        converged: Whether the stopping rule was met before the iteration cap.
        residual: The last sup-norm change of V (value iteration) or 0 (policy iteration).
    """

    values: np.ndarray
    q: np.ndarray
    policy: np.ndarray
    iterations: int
    converged: bool
    residual: float


def value_iteration(
    mdp: TabularMDP, *, tol: float = 1e-6, max_iter: int = 100_000, initial: np.ndarray | None = None
) -> Solution:
    """Solve an MDP by synchronous value iteration.

    Stops when the sup-norm change of V falls below ``tol``. Each sweep is one gather
    ``V[next_states]`` and a reduction over outcomes: there is no Python loop over states.

    Example:
        >>> import numpy as np
        >>> from coachbot.planning.mdp import TabularMDP
        >>> ns = np.array([[[1], [1]]]); p = np.ones((1, 2, 1)); r = np.array([[[5.0], [0.0]]])
        >>> sol = value_iteration(TabularMDP(ns, p, r, np.array([False, True]), 0.9, ("go",)))
        >>> float(sol.values[0])
        5.0
    """
    values = np.zeros(mdp.n_states) if initial is None else np.asarray(initial, dtype=float).copy()
    values[mdp.terminal] = 0.0
    if max_iter < 1:
        raise ValueError(f"max_iter must be >= 1, got {max_iter!r}")
    residual = np.inf
    for iteration in range(1, max_iter + 1):
        q = mdp.backup(values)
        new_values = q.max(axis=0)
        residual = float(np.max(np.abs(new_values - values)))
        values = new_values
        if residual < tol:
            return Solution(values, q, q.argmax(axis=0), iteration, True, residual)
    return Solution(values, q, q.argmax(axis=0), max_iter, False, residual)


def evaluate_policy(mdp: TabularMDP, policy: np.ndarray) -> np.ndarray:
    """Return V^pi for a deterministic policy by one sparse linear solve of (I - gamma P_pi) V = R_pi."""
    s = mdp.n_states
    idx = np.arange(s)
    live = ~mdp.terminal
    ns = mdp.next_states[policy, idx]  # [S, K]
    pr = mdp.probs[policy, idx] * live[:, None]  # terminal rows get no outgoing mass
    k = ns.shape[1]
    p_pi = sp.csr_matrix((pr.ravel(), (np.repeat(idx, k), ns.ravel())), shape=(s, s))
    r_pi = mdp.expected_rewards[policy, idx] * live
    a = sp.identity(s, format="csr") - mdp.gamma * p_pi
    return np.asarray(spla.spsolve(a.tocsc(), r_pi), dtype=float)


def policy_iteration(mdp: TabularMDP, *, max_iter: int = 1_000, initial_policy: np.ndarray | None = None) -> Solution:
    """Solve an MDP by Howard's policy iteration with exact sparse policy evaluation.

    An action is replaced only when another is better by more than 1e-10, so the loop cannot
    flip between tied actions. With gamma = 1 every non-terminal state must reach a terminal one.
    """
    policy = np.zeros(mdp.n_states, dtype=np.int64) if initial_policy is None else np.asarray(initial_policy).copy()
    idx = np.arange(mdp.n_states)
    for iteration in range(1, max_iter + 1):
        values = evaluate_policy(mdp, policy)
        q = mdp.backup(values)
        best = q.argmax(axis=0)
        improve = q[best, idx] > q[policy, idx] + 1e-10
        if not improve.any():
            return Solution(values, q, policy, iteration, True, 0.0)
        policy = np.where(improve, best, policy)
    values = evaluate_policy(mdp, policy)
    return Solution(values, mdp.backup(values), policy, max_iter, False, 0.0)
