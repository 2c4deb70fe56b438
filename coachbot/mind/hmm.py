"""The RARE-HMM family with pomegranate (``DenseHMM`` forward on torch), and brute-force checks.

Thesis 3.1.3 defines a RARE-HMM per reward hypothesis, lambda = {S, O, M, pi, A, B, tau}: hidden
world states, A from the MDP's dynamics composed with the hypothesis's policy. When the world
state is observed, as on a board or a grid, the hidden part that is left is the comprehension
itself. So coachbot makes the *comprehension vector* the hidden state of one ``DenseHMM`` with
2^n states, and feeds the world in as precomputed log-emissions, ``emissions[0, t, h] =
log pi_h(a_t | w_t)`` (shape ``(1, length, 2^n)``, pomegranate's ``emissions=`` argument):

- identity edges give the thesis's family of static hypotheses, one independent chain per
  hypothesis (:func:`family_log_likelihoods`);
- sticky edges let comprehension change during play (:func:`forward`, used by
  :class:`~coachbot.mind.comprehension.ComprehensionFilter`).

:func:`world_state_log_likelihood` is the thesis's literal RARE-HMM (hidden world states, noisy
observations) for small MDPs; :func:`brute_force_log_likelihood` enumerates every hidden path of
any of these HMMs and is what the tests check pomegranate against.

pomegranate computes in float32: log-likelihoods agree with float64 to about 1e-5 per step.
Importing it costs a few seconds (numba compiles in ``apricot``), so it happens inside the
functions; :func:`warm_up` does it ahead of time (the TUI calls it in a background worker).
"""

from __future__ import annotations

import itertools
from functools import lru_cache

import numpy as np


def warm_up() -> None:
    """Import pomegranate's HMM module (a few seconds, once per process)."""
    import pomegranate.hmm  # noqa: F401


@lru_cache(maxsize=8)
def _model(k: int, edges_key: bytes | None):
    """A ``DenseHMM`` with ``k`` hidden states and the given log-free edges (identity when None).

    Emissions are always passed in, so the distributions are placeholders; one object repeated
    ``k`` times keeps construction cheap. Starts are swapped in per call.
    """
    import torch
    from pomegranate.distributions import Categorical
    from pomegranate.hmm import DenseHMM

    placeholder = Categorical([[0.5, 0.5]])
    if edges_key is None:
        edges = np.eye(k, dtype=np.float32)
    else:
        edges = np.frombuffer(edges_key, dtype=np.float32).reshape(k, k)
    uniform = np.full(k, 1.0 / k, dtype=np.float32)
    model = DenseHMM([placeholder] * k, edges=edges, starts=uniform / uniform.sum(), ends=np.ones(k, np.float32))
    model.requires_grad_(False)
    return model, torch


def forward(log_emissions: np.ndarray, prior: np.ndarray, transition: np.ndarray | None = None) -> np.ndarray:
    """pomegranate's forward algorithm: ``log P(o_1..o_t, h_t = h)`` for every t and h.

    Args:
        log_emissions: float ``[length, k]`` or ``[batch, length, k]``: log P(o_t | h).
        prior: float ``[k]``, P(h_1) (need not be exactly normalised in float32).
        transition: float ``[k, k]`` row-stochastic P(h_{t+1} | h_t); None for identity
            (comprehension that does not change: the thesis's family of static RARE-HMMs).

    Returns:
        float64 ``[length, k]`` (or ``[batch, length, k]``) of log forward variables.

    Example:
        >>> e = np.log(np.array([[0.5, 0.1], [0.5, 0.1]]))
        >>> forward(e, np.array([0.5, 0.5]))[-1].round(3).tolist()   # log(0.5*0.25), log(0.5*0.01)
        [-2.079, -5.298]
    """
    e = np.asarray(log_emissions, dtype=np.float32)
    single = e.ndim == 2
    if single:
        e = e[None]
    k = e.shape[-1]
    key = None if transition is None else np.ascontiguousarray(transition, dtype=np.float32).tobytes()
    model, torch = _model(k, key)
    with np.errstate(divide="ignore"):
        starts = np.log(np.asarray(prior, dtype=np.float64))
    model.starts = torch.nn.Parameter(torch.from_numpy(starts.astype(np.float32)), requires_grad=False)
    with torch.no_grad():
        f = model.forward(emissions=torch.from_numpy(np.ascontiguousarray(e))).numpy().astype(np.float64)
    return f[0] if single else f


def log_sum_exp(x: np.ndarray, axis: int = -1) -> np.ndarray:
    m = np.max(x, axis=axis, keepdims=True)
    m = np.where(np.isfinite(m), m, 0.0)
    with np.errstate(divide="ignore"):
        return np.squeeze(m, axis) + np.log(np.sum(np.exp(x - m), axis=axis))


def family_log_likelihoods(log_emissions: np.ndarray) -> np.ndarray:
    """log P(T | lambda_h) for every static hypothesis h, from one pomegranate forward pass.

    With identity edges the forward variable of state h is log tau_h + sum_t log P(o_t | h), so
    subtracting the (uniform) start gives each hypothesis's own trajectory likelihood.

    Example:
        >>> e = np.log(np.array([[0.5, 0.1], [0.5, 0.1]]))
        >>> family_log_likelihoods(e).round(3).tolist()
        [-1.386, -4.605]
    """
    e = np.asarray(log_emissions, dtype=float)
    k = e.shape[-1]
    if e.shape[0] == 0:
        return np.zeros(k)
    prior = np.full(k, 1.0 / k)
    return forward(e, prior)[-1] - np.log(prior)


def world_state_log_likelihood(transitions: np.ndarray, log_b: np.ndarray, tau: np.ndarray) -> float:
    """The thesis's literal RARE-HMM: hidden world states, observations with emission matrix B.

    Args:
        transitions: ``A[i, j]`` = P(q_{t+1} = s_j | q_t = s_i) under the hypothesis's policy.
        log_b: ``[length, N]``: log B[s, o_t] of each observation received, for each state.
        tau: ``[N]`` start distribution.

    Returns:
        log P(O | lambda), from pomegranate's forward pass.
    """
    f = forward(log_b, tau, transitions)
    return float(log_sum_exp(f[-1]))


def brute_force_log_likelihood(log_emissions: np.ndarray, prior: np.ndarray,
                               transition: np.ndarray | None = None) -> float:
    """log P(o_1..o_T) by summing over every hidden path (k^T of them: tiny cases only).

    Example:
        >>> e = np.log(np.array([[0.5, 0.1], [0.5, 0.1]]))
        >>> round(brute_force_log_likelihood(e, np.array([0.5, 0.5])), 4)  # log(0.5*0.25 + 0.5*0.01)
        -2.0402
    """
    e = np.asarray(log_emissions, dtype=float)
    length, k = e.shape
    if length == 0:
        return 0.0
    if k**length > 2_000_000:
        raise ValueError(f"{k}^{length} paths is too many to enumerate")
    a = np.eye(k) if transition is None else np.asarray(transition, dtype=float)
    total = 0.0
    for path in itertools.product(range(k), repeat=length):
        p = prior[path[0]] * np.exp(e[0, path[0]])
        for t in range(1, length):
            p *= a[path[t - 1], path[t]] * np.exp(e[t, path[t]])
        total += p
    return float(np.log(total)) if total > 0 else float("-inf")
