"""A tabular MDP in gather form.

Transitions are stored as ``next_states[a, s, k]`` and ``probs[a, s, k]``: from state ``s`` under
action ``a``, outcome ``k`` leads to ``next_states[a, s, k]`` with probability ``probs[a, s, k]``.
Most planning domains have a handful of outcomes per state-action, so this is a sparse
representation with a fixed fan-out ``K``; unused outcomes have probability 0. A Bellman backup is
then one vectorised gather, ``V[next_states]``, with no Python loop over states.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp


@dataclass(frozen=True, eq=False)
class TabularMDP:
    """A finite MDP with sparse transitions and rewards R(s, a, s').

    Attributes:
        next_states: int array ``[A, S, K]`` of successor states.
        probs: float array ``[A, S, K]``; ``probs[a, s].sum() == 1``.
        rewards: float array ``[A, S, K]``, the reward of each outcome, R(s, a, s'_k).
        terminal: bool array ``[S]``. Terminal states are absorbing with zero reward.
        gamma: Discount factor in (0, 1].
        action_names: One name per action.

    Example:
        >>> import numpy as np
        >>> ns = np.array([[[1], [1]]]); p = np.ones((1, 2, 1)); r = np.array([[[5.0], [0.0]]])
        >>> mdp = TabularMDP(ns, p, r, np.array([False, True]), 0.9, ("go",))
        >>> mdp.n_states, mdp.n_actions
        (2, 1)
    """

    next_states: np.ndarray
    probs: np.ndarray
    rewards: np.ndarray
    terminal: np.ndarray
    gamma: float
    action_names: tuple[str, ...]
    expected_rewards: np.ndarray = field(init=False, repr=False)
    _probs_k: np.ndarray = field(init=False, repr=False)
    _next_k: np.ndarray = field(init=False, repr=False)
    _shared_next: np.ndarray | None = field(init=False, repr=False)

    def __post_init__(self) -> None:
        a, s, k = self.next_states.shape
        if self.probs.shape != (a, s, k) or self.rewards.shape != (a, s, k):
            raise ValueError(
                f"probs {self.probs.shape} and rewards {self.rewards.shape} must match next_states {(a, s, k)}"
            )
        if self.terminal.shape != (s,):
            raise ValueError(f"terminal has shape {self.terminal.shape}, expected {(s,)}")
        if len(self.action_names) != a:
            raise ValueError(f"{len(self.action_names)} action names for {a} actions")
        if not 0.0 < self.gamma <= 1.0:
            raise ValueError(f"gamma must be in (0, 1], got {self.gamma!r}")
        sums = self.probs.sum(axis=2)
        if not np.allclose(sums, 1.0, atol=1e-9):
            bad = np.argwhere(~np.isclose(sums, 1.0, atol=1e-9))[0]
            raise ValueError(f"probabilities of action {bad[0]} in state {bad[1]} sum to {sums[tuple(bad)]!r}")
        object.__setattr__(self, "expected_rewards", (self.probs * self.rewards).sum(axis=2))
        # Outcome-major copies make each backup K contiguous passes instead of a reduction over a
        # short trailing axis. When every action shares the same successor table (outcome k means
        # "move k was executed", as in slippery grids), one gather of S*K values serves all actions.
        object.__setattr__(self, "_probs_k", np.ascontiguousarray(self.probs.transpose(2, 0, 1)))
        object.__setattr__(self, "_next_k", np.ascontiguousarray(self.next_states.transpose(2, 0, 1)))
        shared = bool((self.next_states == self.next_states[:1]).all())
        object.__setattr__(self, "_shared_next", self._next_k[:, 0, :].copy() if shared else None)

    @property
    def n_states(self) -> int:
        return int(self.next_states.shape[1])

    @property
    def n_actions(self) -> int:
        return int(self.next_states.shape[0])

    def expected_next(self, values: np.ndarray) -> np.ndarray:
        """Return E[V(s') | s, a] as an ``[A, S]`` array, by gathers over outcomes (no loop over states)."""
        if self._shared_next is not None:
            return np.einsum("kas,ks->as", self._probs_k, values[self._shared_next])
        out = self._probs_k[0] * values[self._next_k[0]]
        for k in range(1, self._next_k.shape[0]):
            out += self._probs_k[k] * values[self._next_k[k]]
        return out

    def backup(self, values: np.ndarray) -> np.ndarray:
        """Return Q[a, s] = E[R(s, a, s')] + gamma * E[V(s')], with terminal states pinned to 0."""
        q = self.expected_next(values)
        q *= self.gamma
        q += self.expected_rewards
        q[:, self.terminal] = 0.0
        return q

    def transition_matrix(self, action: int) -> sp.csr_matrix:
        """Return P[a] as an ``S x S`` CSR matrix (duplicate outcomes are summed)."""
        s, k = self.n_states, self.next_states.shape[2]
        rows = np.repeat(np.arange(s), k)
        return sp.csr_matrix(
            (self.probs[action].ravel(), (rows, self.next_states[action].ravel())), shape=(s, s)
        )

    def with_rewards(self, rewards: np.ndarray) -> "TabularMDP":
        """Return the same dynamics with another reward array ``[A, S, K]``."""
        return TabularMDP(self.next_states, self.probs, rewards, self.terminal, self.gamma, self.action_names)
