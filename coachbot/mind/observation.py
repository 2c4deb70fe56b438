"""RARE's observation function: from trajectory likelihoods to a belief over hypotheses.

The thesis (3.1.3) proposes a softmax over the trajectory likelihoods themselves::

    P(o_i | s) = exp(P(T | o_i)) / sum_j exp(P(T | o_j))

Because P(T | o) is a probability, a product of per-step action probabilities that is tiny after
a few moves, every exp(P) is about 1 and this distribution is nearly uniform: it ranks the
hypotheses correctly but hardly separates them. The normalised Bayesian posterior
P(o_i | T) = P(T | o_i) P(o_i) / sum_j P(T | o_j) P(o_j), a softmax over *log*-likelihoods, is
what the likelihoods actually support; it is coachbot's default (``docs/rare.md``).
"""

from __future__ import annotations

import numpy as np

OBSERVATIONS = ("bayes", "thesis")


def bayes_posterior(log_likelihood: np.ndarray, log_prior: np.ndarray | None = None) -> np.ndarray:
    """Normalised Bayesian posterior from log-likelihoods (a uniform prior by default).

    Example:
        >>> bayes_posterior(np.log(np.array([0.02, 0.01, 0.01]))).round(2).tolist()
        [0.5, 0.25, 0.25]
    """
    z = np.asarray(log_likelihood, dtype=float)
    if log_prior is not None:
        z = z + log_prior
    if z.size == 0:
        return z
    finite = np.isfinite(z)
    if not finite.any():
        return np.full(z.shape, 1.0 / z.size)
    z = np.where(finite, z - z[finite].max(), -np.inf)
    p = np.exp(z)
    return p / p.sum()


def thesis_softmax(log_likelihood: np.ndarray) -> np.ndarray:
    """The thesis's observation function: softmax over the raw likelihoods P(T | o).

    Example:
        >>> thesis_softmax(np.log(np.array([0.02, 0.01, 0.01]))).round(4).tolist()
        [0.3356, 0.3322, 0.3322]
    """
    z = np.exp(np.asarray(log_likelihood, dtype=float))
    if z.size == 0:
        return z
    z = z - z.max()
    p = np.exp(z)
    return p / p.sum()


def observe(log_likelihood: np.ndarray, kind: str = "bayes", log_prior: np.ndarray | None = None) -> np.ndarray:
    """Belief over hypotheses with the observation function ``kind`` (``"bayes"`` or ``"thesis"``)."""
    if kind == "bayes":
        return bayes_posterior(log_likelihood, log_prior)
    if kind == "thesis":
        return thesis_softmax(log_likelihood if log_prior is None else log_likelihood + log_prior)
    raise ValueError(f"observation function must be one of {OBSERVATIONS}, got {kind!r}")


def uniform(size: int) -> np.ndarray:
    """The belief with no evidence (zero factors, or an empty trajectory)."""
    return np.full(max(size, 1), 1.0 / max(size, 1))
