"""Reward factors and comprehension hypotheses.

RARE decomposes the true reward into factors r_1..r_n. A comprehension hypothesis is the subset
of factors a player knows: the boolean comprehension vector C of the RARE-POMDP state. Here a
hypothesis is an int bit mask, bit i set = factor i known, so the 2^n hypotheses are simply
``range(2 ** n)``. Factors may be *imagined* (rules the player believes in that the task does not
have); the true comprehension is "every real factor, no imagined one".
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

#: More than this many factors is refused: 2^n hypotheses must fit comfortably in memory.
MAX_FACTORS = 16


@dataclass(frozen=True)
class Factor:
    """One reward factor.

    Attributes:
        id: Short id used in files and events (``"row"``, ``"r2"``).
        name: How the coach names it (``"the row rule"``).
        phrase: What it says (``"each colour appears only once in a row"``).
        imagined: True for a factor the task does not have (a believed, non-existent rule).
    """

    id: str
    name: str
    phrase: str
    imagined: bool = False


@dataclass(frozen=True)
class HypothesisSpace:
    """The 2^n comprehension hypotheses over ``factors``.

    Example:
        >>> space = HypothesisSpace((Factor("r1", "r1", ""), Factor("r2", "r2", "")))
        >>> space.size, space.index(["r1"]), space.ids(3)
        (4, 1, ('r1', 'r2'))
        >>> space.label(1)
        'knows r1; lacks r2'
    """

    factors: tuple[Factor, ...]

    def __post_init__(self) -> None:
        if len(self.factors) > MAX_FACTORS:
            raise ValueError(f"at most {MAX_FACTORS} factors (2^n hypotheses), got {len(self.factors)}")
        ids = [f.id for f in self.factors]
        if len(set(ids)) != len(ids):
            raise ValueError(f"factor ids must be unique, got {ids}")

    @property
    def n(self) -> int:
        return len(self.factors)

    @property
    def size(self) -> int:
        return 1 << self.n

    @cached_property
    def masks(self) -> np.ndarray:
        """bool ``[2^n, n]``: ``masks[h, i]`` is True when hypothesis h knows factor i."""
        h = np.arange(self.size)[:, None]
        return ((h >> np.arange(self.n)[None, :]) & 1).astype(bool)

    def position(self, factor_id: str) -> int:
        for i, f in enumerate(self.factors):
            if f.id == factor_id:
                return i
        raise KeyError(f"no factor {factor_id!r}; factors are {[f.id for f in self.factors]}")

    def index(self, ids) -> int:
        """The hypothesis that knows exactly the factors ``ids``."""
        h = 0
        for fid in ids:
            h |= 1 << self.position(fid)
        return h

    def ids(self, h: int) -> tuple[str, ...]:
        return tuple(f.id for i, f in enumerate(self.factors) if h >> i & 1)

    def missing(self, h: int, *, real_only: bool = True) -> tuple[str, ...]:
        """The factors ``h`` does not know (real ones only, by default)."""
        return tuple(f.id for i, f in enumerate(self.factors) if not h >> i & 1 and not (real_only and f.imagined))

    def label(self, h: int) -> str:
        """``knows a, b; lacks c`` (imagined factors held are listed as ``imagines x``)."""
        real_known = [f.id for i, f in enumerate(self.factors) if h >> i & 1 and not f.imagined]
        imagined = [f.id for i, f in enumerate(self.factors) if h >> i & 1 and f.imagined]
        lacks = self.missing(h)
        parts = ["knows " + ", ".join(real_known) if real_known else "knows nothing"]
        if lacks:
            parts.append("lacks " + ", ".join(lacks))
        if imagined:
            parts.append("imagines " + ", ".join(imagined))
        return "; ".join(parts)

    @property
    def truth(self) -> int:
        """Every real factor and no imagined one: the comprehension of an expert."""
        return sum(1 << i for i, f in enumerate(self.factors) if not f.imagined)

    def neighbours(self, h: int) -> list[int]:
        """The hypotheses one factor away from ``h`` (one factor learned or forgotten)."""
        return [h ^ (1 << i) for i in range(self.n)]

    def marginals(self, posterior: np.ndarray) -> np.ndarray:
        """P(factor i known) for each factor, from a posterior over all 2^n hypotheses."""
        return posterior @ self.masks


def summarise(space: HypothesisSpace, posterior: np.ndarray, *, moves: int, observation: str,
              log_likelihood: float, top: int = 8) -> dict:
    """A JSON-ready belief: the ``top`` hypotheses with labels, each factor's marginal, the best guess."""
    order = sorted(range(len(posterior)), key=lambda h: (-posterior[h], h))[:top]
    marg = space.marginals(posterior) if space.n else np.zeros(0)
    return {
        "moves": moves,
        "observation": observation,
        "hypotheses": [{"h": int(h), "label": space.label(h), "lacks": list(space.missing(h)),
                        "imagines": [f.id for i, f in enumerate(space.factors) if f.imagined and h >> i & 1],
                        "p": round(float(posterior[h]), 4)} for h in order],
        "marginals": {f.id: round(float(m), 4) for f, m in zip(space.factors, marg)},
        "map": int(order[0]),
        "log_likelihood": round(float(log_likelihood), 4),
    }
