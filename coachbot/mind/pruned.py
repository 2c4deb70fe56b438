"""A pruned belief for many factors: a top-k beam over the hypothesis lattice.

With n factors there are 2^n hypotheses, and the expensive part is not the arithmetic of the
posterior but producing each hypothesis's policy (a value iteration per hypothesis on a grid, a
look-ahead solve per believed rule set on a board). The beam keeps the ``k`` best hypotheses and,
after every move, adds their one-factor neighbours (a factor learned or forgotten), scoring a
newcomer on the whole trajectory so far. Only those hypotheses ever need a policy.

After each move the beam is also re-searched: the neighbours of its best members are scored
until the best ``k`` stop changing, a local search over the lattice. A hypothesis's score is
exactly the static family's log-likelihood, the same number exact
enumeration computes, so the only approximation is *which* hypotheses are looked at: if the best
one is never reached by one-factor steps from the beam, the beam's top-1 disagrees with exact
enumeration. ``coachbot bench rare`` measures how often that happens.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

#: Scores this close count as tied; at most ``TIE_FACTOR * k`` tied hypotheses stay in the beam.
TIE_TOL = 1e-9
TIE_FACTOR = 8

#: ``scores(hypotheses, steps)`` -> float ``[len(steps), len(hypotheses)]`` of log P(o_t | h).
EmissionFn = Callable[[np.ndarray, range], np.ndarray]


class BeamBelief:
    """Top-k beam belief over comprehension hypotheses (bit masks over ``n`` factors).

    Args:
        n: Number of factors.
        k: Beam width (hypotheses kept after each move).
        emissions: ``emissions(hs, steps)``: log-emissions of hypotheses ``hs`` at past ``steps``.
        start: The hypothesis (or hypotheses) the search starts around, e.g. the expert's
            comprehension and the empty one: both ends of the lattice.
        max_rounds: Local-search rounds per move (default ``n``).

    Example:
        >>> table = np.log(np.array([[0.1, 0.2, 0.3, 0.4]]))     # one move, four hypotheses
        >>> beam = BeamBelief(2, 2, lambda hs, steps: table[list(steps)][:, hs], start=0)
        >>> beam.observe()
        >>> beam.top()[0]
        3
    """

    def __init__(self, n: int, k: int, emissions: EmissionFn, *, start: int | tuple[int, ...] = 0,
                 max_rounds: int | None = None):
        if k < 1:
            raise ValueError(f"beam width must be >= 1, got {k!r}")
        self.n, self.k, self.emissions = n, k, emissions
        self.max_rounds = n if max_rounds is None else max_rounds
        self.moves = 0
        self.scored = 0  # hypothesis-steps scored (the work done)
        starts = (start,) if isinstance(start, int) else tuple(start)
        seeds = [h for s in starts for h in [s] + [s ^ (1 << i) for i in range(n)]]
        self.support: dict[int, float] = {h: 0.0 for h in seeds}

    def observe(self) -> None:
        """Condition on the newest move (``emissions`` must already know it).

        The beam's members are updated with the new move's emission; then local search: the
        one-factor neighbours of the top ``k`` are scored on the whole trajectory, and this repeats
        until the top ``k`` stop changing (at most ``max_rounds`` times), so the beam can move
        several factors away in one move when the evidence says so.
        """
        t = self.moves
        self.moves += 1
        hs = np.fromiter(self.support, dtype=np.int64)
        e = self.emissions(hs, range(t, t + 1))[0]
        self.scored += len(hs)
        for h, v in zip(hs.tolist(), e.tolist()):
            self.support[h] += v
        keep = self._best(self.k)
        for _ in range(self.max_rounds):
            newcomers = sorted({h ^ (1 << i) for h in keep for i in range(self.n)} - set(self.support))
            if newcomers:
                arr = np.array(newcomers, dtype=np.int64)
                past = self.emissions(arr, range(0, self.moves)).sum(axis=0)
                self.scored += len(arr) * self.moves
                self.support.update(zip(newcomers, past.tolist()))
            new_keep = self._best(self.k)
            if new_keep == keep:
                break
            keep = new_keep
        # Forget what is neither in the beam nor next to it (it is re-scored if it comes back).
        near = set(keep) | {h ^ (1 << i) for h in keep for i in range(self.n)}
        self.support = {h: v for h, v in self.support.items() if h in near}

    def _best(self, k: int) -> list[int]:
        """The ``k`` best, plus any tied with the k-th (up to ``TIE_FACTOR * k``).

        Early in a trajectory many hypotheses explain the moves equally well (the factors they
        differ in have not mattered yet); cutting such a tie by index would leave the search stuck
        on one arbitrary side of it. Order: highest score, then lower index (deterministic).
        """
        order = sorted(self.support, key=lambda h: (-self.support[h], h))
        if len(order) <= k:
            return order
        edge = self.support[order[k - 1]] - TIE_TOL
        end = k
        while end < len(order) and end < TIE_FACTOR * k and self.support[order[end]] >= edge:
            end += 1
        return order[:end]

    def top(self, k: int = 1) -> list[int]:
        return sorted(self.support, key=lambda h: (-self.support[h], h))[:k]

    def posterior(self) -> dict[int, float]:
        """Normalised posterior over the support (hypotheses outside it get 0)."""
        hs = list(self.support)
        z = np.array([self.support[h] for h in hs])
        p = np.exp(z - z.max())
        p /= p.sum()
        return dict(zip(hs, p.tolist()))

    def marginals(self) -> np.ndarray:
        """P(factor i known), from the support."""
        out = np.zeros(self.n)
        for h, p in self.posterior().items():
            for i in range(self.n):
                if h >> i & 1:
                    out[i] += p
        return out
