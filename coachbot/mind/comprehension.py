"""The comprehension HMM beyond the thesis: comprehension that sticks, drifts and is learned.

The thesis treats a player's comprehension as fixed over the observed trajectory. Its own
limitations section notes that people learn during play, above all right after being told
something. Here the hidden state is the comprehension vector (a hypothesis bit mask), and:

- between two moves each factor flips independently with probability ``sticky`` (0 gives the
  thesis's static family);
- right after the coach explains factor i, a player lacking it learns it with probability
  ``learn``;
- the emission of hypothesis h at move t is ``log pi_h(a_t | w_t)``: the observed world state w_t
  conditions it.

Both transitions factorise over factors, so the exact filter applies them in O(n 2^n) per move
(one 2x2 matrix per factor axis) rather than with a dense 2^n x 2^n matrix. The pomegranate
backend runs the same model with dense edges through :func:`coachbot.mind.hmm.forward`, split
into segments at each explanation (the learning transition is not time-homogeneous).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from coachbot.mind.hmm import log_sum_exp
from coachbot.mind.observation import observe

BACKENDS = ("numpy", "pomegranate")


def _flip(sticky: float) -> np.ndarray:
    return np.array([[1.0 - sticky, sticky], [sticky, 1.0 - sticky]])


def _learn(p: float) -> np.ndarray:
    return np.array([[1.0 - p, p], [0.0, 1.0]])


def apply_factored(belief: np.ndarray, n: int, matrices: dict[int, np.ndarray]) -> np.ndarray:
    """Push ``belief`` [2^n] through per-factor 2x2 transition matrices (factor i -> matrix).

    Hypothesis h's bit i is axis ``n - 1 - i`` of ``belief.reshape((2,) * n)``.

    Example:
        >>> apply_factored(np.array([1.0, 0, 0, 0]), 2, {0: _learn(0.5)}).tolist()
        [0.5, 0.5, 0.0, 0.0]
    """
    if n == 0 or not matrices:
        return belief.copy()
    b = belief.reshape((2,) * n)
    for i, m in matrices.items():
        axis = n - 1 - i
        b = np.moveaxis(np.tensordot(b, m, axes=([axis], [0])), -1, axis)
    return b.reshape(-1)


def dense_transition(n: int, matrices: dict[int, np.ndarray]) -> np.ndarray:
    """The dense ``[2^n, 2^n]`` matrix of the same per-factor transitions (for pomegranate and tests)."""
    out = np.ones((1, 1))
    for i in reversed(range(n)):
        out = np.kron(out, matrices.get(i, np.eye(2)))
    return out


def sticky_matrices(n: int, sticky: float) -> dict[int, np.ndarray]:
    return {i: _flip(sticky) for i in range(n)} if sticky > 0 else {}


def learning_matrices(factor: int, learn: float) -> dict[int, np.ndarray]:
    return {factor: _learn(learn)}


@dataclass
class ComprehensionFilter:
    """Exact filtering of the comprehension HMM over all 2^n hypotheses.

    Args:
        n: Number of factors.
        sticky: Per-move, per-factor flip probability (0: static comprehension, the thesis).
        backend: ``"numpy"`` (incremental, float64) or ``"pomegranate"`` (DenseHMM forward over the
            moves since the last explanation, float32).
        prior: Optional prior over the 2^n hypotheses (uniform by default).

    Example:
        >>> f = ComprehensionFilter(1)
        >>> f.observe(np.log(np.array([0.2, 0.8])))
        >>> f.posterior().round(2).tolist()
        [0.2, 0.8]
    """

    n: int
    sticky: float = 0.0
    backend: str = "numpy"
    prior: np.ndarray | None = None
    moves: int = 0
    skipped: int = 0  # moves with probability 0 under every hypothesis in play, left out
    log_likelihood: float = 0.0
    _log_post: np.ndarray = field(init=False, repr=False)
    _segment_prior: np.ndarray = field(init=False, repr=False)
    _segment: list[np.ndarray] = field(init=False, repr=False)
    _segment_ll: float = field(init=False, repr=False, default=0.0)
    _static_ll: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if self.backend not in BACKENDS:
            raise ValueError(f"backend must be one of {BACKENDS}, got {self.backend!r}")
        if not 0.0 <= self.sticky < 0.5:
            raise ValueError(f"sticky must be in [0, 0.5), got {self.sticky!r}")
        size = 1 << self.n
        prior = np.full(size, 1.0 / size) if self.prior is None else np.asarray(self.prior, float) / np.sum(self.prior)
        self.prior = prior
        with np.errstate(divide="ignore"):
            self._log_post = np.log(prior)
        self._segment_prior = prior
        self._segment = []
        self._static_ll = np.zeros(size)
        self._explained = False
        self._segment_after_move = False

    @property
    def size(self) -> int:
        return 1 << self.n

    def observe(self, log_emission: np.ndarray) -> None:
        """Condition on one move: ``log_emission[h] = log pi_h(a_t | w_t)``."""
        e = np.asarray(log_emission, dtype=float)
        if e.shape != (self.size,):
            raise ValueError(f"expected {self.size} log-emissions, got shape {e.shape}")
        # A move no hypothesis still in play could make (e.g. a staging that breaks every rule) says
        # nothing about comprehension, and conditioning on it would give 0/0: it is skipped.
        if self.backend == "pomegranate":
            self._segment.append(e)
            if not self._refresh_segment():
                self._segment.pop()
                self.skipped += 1
                return
        else:
            log_prior = self._log_post
            if self.moves > 0 and self.sticky > 0:
                log_prior = self._push(log_prior, sticky_matrices(self.n, self.sticky))
            z = log_prior + e
            step = float(log_sum_exp(z))
            if not np.isfinite(step):
                self.skipped += 1
                return
            self.log_likelihood += step
            self._log_post = z - step
        self._static_ll += e
        self.moves += 1

    def explain(self, factor: int, learn: float) -> None:
        """The coach has just explained ``factor``: a player lacking it learns it with probability ``learn``."""
        self._explained = True
        if self.backend == "pomegranate":
            self._close_segment()
        self._log_post = self._push(self._log_post, learning_matrices(factor, learn))
        if self.backend == "pomegranate":
            post = np.exp(self._log_post - self._log_post.max())
            self._segment_prior = post / post.sum()
            self._segment_after_move = self.moves > 0

    def posterior(self, kind: str = "bayes") -> np.ndarray:
        """P(current comprehension | moves so far). ``kind="thesis"`` applies the thesis's softmax
        over the static trajectory likelihoods P(T | lambda_h) instead (see :mod:`~coachbot.mind.observation`)."""
        if self.n == 0 or self.moves == 0 and not self._explained:
            return np.full(self.size, 1.0 / self.size)
        if kind == "thesis":
            return observe(self._static_ll, "thesis")
        p = np.exp(self._log_post - self._log_post.max())
        return p / p.sum()

    def static_log_likelihoods(self) -> np.ndarray:
        """log P(T | lambda_h) of the whole trajectory under each static hypothesis."""
        return self._static_ll.copy()

    # ------------------------------------------------------------------ internals
    def _push(self, log_b: np.ndarray, matrices: dict[int, np.ndarray]) -> np.ndarray:
        if not matrices:
            return log_b
        m = log_b.max()
        p = apply_factored(np.exp(log_b - m), self.n, matrices)
        with np.errstate(divide="ignore"):
            return np.log(p) + m

    def _refresh_segment(self) -> bool:
        """Re-run the forward pass over the open segment; False (and no change) if it has probability 0."""
        from coachbot.mind.hmm import forward

        transition = None
        if self.sticky > 0:
            transition = dense_transition(self.n, sticky_matrices(self.n, self.sticky))
        starts = self._segment_prior
        if self._segment_after_move and self.sticky > 0:  # the move boundary before the segment's first move
            starts = apply_factored(starts, self.n, sticky_matrices(self.n, self.sticky))
        f = forward(np.stack(self._segment), starts, transition)[-1]
        ll = float(log_sum_exp(f))
        if not np.isfinite(ll):
            return False
        self.log_likelihood += ll - self._segment_ll
        self._segment_ll = ll
        self._log_post = f - ll
        return True

    def _close_segment(self) -> None:
        self._segment = []
        self._segment_ll = 0.0
