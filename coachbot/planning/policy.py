"""Policies derived from Q-values."""

from __future__ import annotations

import numpy as np


def greedy_policy(q: np.ndarray) -> np.ndarray:
    """Return the argmax action per state of ``q[a, s]``; ties go to the lowest action index."""
    return np.asarray(q.argmax(axis=0), dtype=np.int64)


def boltzmann_policy(q: np.ndarray, beta: float) -> np.ndarray:
    """Return pi[s, a] proportional to exp(beta * Q[a, s]), computed stably.

    ``beta`` is the rationality: 0 is uniformly random, large beta approaches greedy.

    Example:
        >>> import numpy as np
        >>> boltzmann_policy(np.array([[0.0], [0.0]]), 3.0).tolist()
        [[0.5, 0.5]]
    """
    if beta < 0:
        raise ValueError(f"beta must be >= 0, got {beta!r}")
    z = beta * q.T
    z = z - z.max(axis=1, keepdims=True)
    e = np.exp(z)
    return e / e.sum(axis=1, keepdims=True)
