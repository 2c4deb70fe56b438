"""Boltzmann policies of every comprehension hypothesis on a gridworld, by batched value iteration.

A gridworld's reward factors are cells with a reward for entering them (the +10 and +100 of the
thesis's Fig. 3.2). Hypothesis h believes the reward ``step + sum of the factors it knows``, and
acts Boltzmann-rationally on its own Q-values: pi_h(a | s) proportional to exp(beta Q_h(s, a)).
All requested hypotheses are solved together, one value array ``[H, S]``, so 1,024 hypotheses
on a small grid take a fraction of a second; results are cached per hypothesis, so the beam
(:mod:`~coachbot.mind.pruned`) only ever pays for the hypotheses it looks at.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from coachbot.planning.grid import GridMDP


@dataclass
class GridHypotheses:
    """Policies of comprehension hypotheses over a grid's reward factors.

    Args:
        grid: The gridworld (its dynamics and terminal cells are the world's, known to everyone).
        factor_enter: float ``[n, S]``: the reward of entering state s under factor i.
        step_reward: The reward of every move, known to every hypothesis.
        beta: Boltzmann rationality.
        tol: Value iteration tolerance; ``max_iter`` its cap.

    Example:
        >>> from coachbot.planning.grid import grid_mdp
        >>> g = grid_mdp(np.ones((1, 3), bool), terminal=np.array([[True, False, False]]))
        >>> enter = np.zeros((1, 3)); enter[0, 0] = 10.0
        >>> hyp = GridHypotheses(g, enter.reshape(1, -1), -1.0, beta=2.0)
        >>> int(np.argmax(hyp.log_policies(np.array([1]))[0, 1]))  # knows the +10: goes west
        3
    """

    grid: GridMDP
    factor_enter: np.ndarray
    step_reward: float
    beta: float
    tol: float = 1e-6
    max_iter: int = 5_000
    solved: int = 0
    _cache: dict[int, np.ndarray] = field(default_factory=dict, repr=False)

    def __post_init__(self) -> None:
        mdp = self.grid.mdp
        ns, p = mdp.next_states, mdp.probs
        moved = ns != np.arange(mdp.n_states)[None, :, None]
        base = np.where(mdp.terminal[None, :, None], 0.0, np.full(ns.shape, self.step_reward))
        self._base_er = (p * base).sum(axis=2)  # [A, S]
        fe = np.asarray(self.factor_enter, dtype=float)
        contrib = np.where(moved[None], fe[:, ns], 0.0)  # [n, A, S, K]
        contrib[:, :, mdp.terminal, :] = 0.0
        self._factor_er = (p[None] * contrib).sum(axis=3)  # [n, A, S]
        # P(s' | s, a) as a dense [A, S, S] table for the emissions of observed moves.
        a_, s_ = mdp.n_actions, mdp.n_states
        dense = np.zeros((a_, s_, s_))
        for k in range(ns.shape[2]):
            np.add.at(dense, (np.arange(a_)[:, None], np.arange(s_)[None, :], ns[:, :, k]), p[:, :, k])
        self._next_prob = dense

    @property
    def n(self) -> int:
        return int(self.factor_enter.shape[0])

    def q_values(self, hs: np.ndarray) -> np.ndarray:
        """Batched value iteration: ``Q[h, a, s]`` for the hypotheses ``hs`` (not cached)."""
        mdp = self.grid.mdp
        hs = np.asarray(hs, dtype=np.int64)
        masks = ((hs[:, None] >> np.arange(self.n)[None, :]) & 1).astype(float)  # [H, n]
        er = self._base_er[None] + np.tensordot(masks, self._factor_er, axes=(1, 0))  # [H, A, S]
        v = np.zeros((len(hs), mdp.n_states))
        ns, p = mdp.next_states, mdp.probs
        term = mdp.terminal
        q = er.copy()
        for _ in range(self.max_iter):
            q = er + mdp.gamma * (p[None] * v[:, ns]).sum(axis=3)
            q[:, :, term] = 0.0
            new = q.max(axis=1)
            if np.max(np.abs(new - v), initial=0.0) < self.tol:
                v = new
                break
            v = new
        self.solved += len(hs)
        return q

    def log_policies(self, hs: np.ndarray) -> np.ndarray:
        """log pi_h(a | s) as ``[len(hs), S, A]``, solving (in one batch) the hypotheses not yet cached."""
        hs = np.asarray(hs, dtype=np.int64)
        missing = sorted({int(h) for h in hs} - set(self._cache))
        if missing:
            q = self.q_values(np.array(missing))
            z = self.beta * q.transpose(0, 2, 1)  # [H, S, A]
            z = z - z.max(axis=2, keepdims=True)
            logp = z - np.log(np.exp(z).sum(axis=2, keepdims=True))
            for h, lp in zip(missing, logp):
                self._cache[h] = lp
        return np.stack([self._cache[int(h)] for h in hs]) if len(hs) else np.zeros((0, 0, 0))

    def move_log_likelihood(self, hs: np.ndarray, state: int, next_state: int) -> np.ndarray:
        """log P(s' | s, h) = log sum_a pi_h(a | s) T(s' | s, a): the emission of one observed move."""
        lp = self.log_policies(hs)[:, state, :]  # [H, A]
        t = self._next_prob[:, state, next_state]  # [A]
        with np.errstate(divide="ignore"):
            return np.log(np.exp(lp) @ t)

    def clear(self) -> None:
        self._cache.clear()
