"""The shared PMF: per-cell probabilities that a cell holds a target, updated by Bayes' rule.

Cells are independent Bernoulli variables (the thesis's "multivariate PMF"): ``pmf[s]`` is the
probability that state ``s`` holds a target. A noisy sensor reading ``z`` at a cell with false-positive
rate ``fp`` = P(z=1 | empty) and false-negative rate ``fn`` = P(z=0 | target) gives

    P(target | z=1) = p (1 - fn) / (p (1 - fn) + (1 - p) fp)
    P(target | z=0) = p fn / (p fn + (1 - p) (1 - fp))

A probability of exactly 0 or 1 is a fixed point of both updates, except when a perfect sensor
contradicts it (e.g. ``fn = 0`` and a negative reading at ``p = 1``): the denominator is then 0, and
the belief is kept rather than turned into NaN.
"""

from __future__ import annotations

import numpy as np


def check_rate(name: str, value: float) -> float:
    """Return ``value`` as a float if it is a probability, else raise ValueError naming it."""
    v = float(value)
    if not 0.0 <= v <= 1.0 or v != v:
        raise ValueError(f"{name} must be a probability in [0, 1], got {value!r}")
    return v


def bayes_update(pmf: np.ndarray, states: np.ndarray, readings: np.ndarray, *, fp: float, fn: float) -> np.ndarray:
    """Return a new PMF after sensor ``readings`` (bool) taken at ``states``.

    Readings at the same state are applied in order, so a cell flown over twice counts twice.

    Example:
        >>> import numpy as np
        >>> p = bayes_update(np.array([0.5, 0.5]), np.array([0]), np.array([True]), fp=0.1, fn=0.01)
        >>> round(float(p[0]), 4), float(p[1])
        (0.9083, 0.5)
    """
    out = np.asarray(pmf, dtype=float).copy()
    states = np.asarray(states, dtype=np.int64).ravel()
    readings = np.asarray(readings, dtype=bool).ravel()
    if states.shape != readings.shape:
        raise ValueError(f"{len(states)} states for {len(readings)} readings")
    # Sequential over readings (a few per turn) because repeated cells must compound.
    for s, z in zip(states.tolist(), readings.tolist()):
        out[s] = _posterior(out[s], bool(z), fp, fn)
    return out


def _posterior(p: float, z: bool, fp: float, fn: float) -> float:
    like_target, like_empty = (1.0 - fn, fp) if z else (fn, 1.0 - fp)
    num = p * like_target
    den = num + (1.0 - p) * like_empty
    if den <= 0.0:  # evidence impossible under the current belief with this sensor: keep the belief
        return p
    return min(1.0, max(0.0, num / den))


def posterior_many(pmf: np.ndarray, z: bool, fp: float, fn: float) -> np.ndarray:
    """Vectorised posterior of every cell of ``pmf`` after one reading ``z`` each (used by planners' look-ahead)."""
    p = np.asarray(pmf, dtype=float)
    like_target, like_empty = (1.0 - fn, fp) if z else (fn, 1.0 - fp)
    num = p * like_target
    den = num + (1.0 - p) * like_empty
    safe = np.where(den > 0.0, den, 1.0)
    return np.where(den > 0.0, np.clip(num / safe, 0.0, 1.0), p)


def resolve(pmf: np.ndarray, state: int) -> np.ndarray:
    """Return the PMF after the human's goal action at ``state`` settled it (found and removed, or empty)."""
    out = np.asarray(pmf, dtype=float).copy()
    out[int(state)] = 0.0
    return out


def uniform_prior(n_states: int, n_targets: int) -> np.ndarray:
    """Uniform prior with ``n_targets`` expected targets over ``n_states`` cells (capped at 1 per cell)."""
    if n_states <= 0:
        raise ValueError("a PMF needs at least one state")
    return np.full(n_states, min(1.0, n_targets / n_states))


def cell_entropy(pmf: np.ndarray) -> np.ndarray:
    """Binary entropy of each cell in bits; 0 at p = 0 or 1 (never NaN)."""
    p = np.clip(np.asarray(pmf, dtype=float), 0.0, 1.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        h = -(p * np.log2(p) + (1.0 - p) * np.log2(1.0 - p))
    return np.nan_to_num(h, nan=0.0)


def mean_entropy(pmf: np.ndarray) -> float:
    """Mean binary entropy per cell, in [0, 1] bits: 1 is total uncertainty, 0 a settled map."""
    return float(cell_entropy(pmf).mean()) if len(pmf) else 0.0
