"""When to justify a changed recommendation: value of information (6.4.2, Eq. 6.1-6.5).

The coach models the human's expected policy as the last recommendation the human received
(pi-hat, with the reward it was computed from); the system's policy is the new recommendation.

- Eq. 6.1: ``D = |E_{pi*, s}(R_h) - E_{pi-hat*, s}(R-hat_h)|``, the gap between the reward the system
  expects from the new recommendation and the reward the human expects from theirs, both from the
  human's current state ``s`` (each is the value of its own MDP solution at ``s``).
- Eq. 6.5: ``T = sum_{s' in psi XOR psi-hat} discount ** d(s', s_h)``, over the squares on exactly
  one of the two paths (the new recommendation from ``s`` and the old policy rolled out from ``s``),
  each weighted down with its Euclidean distance from the human: nearby differences matter more.
- Eq. 6.3: ``V(J) = max(alpha D, beta T, gamma D + kappa T)``.
- Eq. 6.4: justify iff ``V(J) - C(J) > 0``.

The timing strategies of 6.4.3: ``always`` (every turn), ``every`` (every ``every``-th turn) and
``voi`` (Eq. 6.4). All hyper-parameters come from the domain file's ``[voi]`` table.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

STRATEGIES = ("always", "every", "voi")


@dataclass(frozen=True)
class VOIParams:
    """Eq. 6.3-6.5 hyper-parameters and the timing strategy."""

    alpha: float = 1.0
    beta: float = 1.0
    gamma: float = 0.5
    kappa: float = 0.5
    cost: float = 2.0
    discount: float = 0.8
    timing: str = "voi"
    every: int = 4

    def __post_init__(self) -> None:
        if self.timing not in STRATEGIES:
            raise ValueError(f"timing must be one of {', '.join(STRATEGIES)}, got {self.timing!r}")
        if self.every < 1:
            raise ValueError(f"every must be >= 1, got {self.every!r}")
        if not 0.0 < self.discount <= 1.0:
            raise ValueError(f"discount must be in (0, 1], got {self.discount!r}")


def reward_mismatch(e_system: float, e_human: float) -> float:
    """Eq. 6.1: ``D = |E_system - E_human|``.

    Example:
        >>> reward_mismatch(3.0, 5.5)
        2.5
    """
    return abs(float(e_system) - float(e_human))


def path_mismatch(new_path: np.ndarray, old_path: np.ndarray, human: np.ndarray, discount: float) -> float:
    """Eq. 6.5: the discounted size of the XOR of two paths of cells (``[n, 2]`` arrays).

    Example:
        >>> import numpy as np
        >>> new = np.array([[0, 0], [0, 1], [0, 2]]); old = np.array([[0, 0], [1, 0]])
        >>> round(path_mismatch(new, old, np.array([0, 0]), 0.5), 4)  # (0,1) d=1, (0,2) d=2, (1,0) d=1
        1.25
    """
    a = {tuple(map(int, c)) for c in np.asarray(new_path).reshape(-1, 2)}
    b = {tuple(map(int, c)) for c in np.asarray(old_path).reshape(-1, 2)}
    diff = sorted(a ^ b)
    if not diff:
        return 0.0
    d = np.sqrt(((np.asarray(diff, dtype=float) - np.asarray(human, dtype=float)) ** 2).sum(axis=1))
    return float((discount ** d).sum())


def value_of_justification(d: float, t: float, p: VOIParams) -> float:
    """Eq. 6.3: the max of the three piecewise-linear filters.

    Example:
        >>> value_of_justification(2.0, 1.0, VOIParams(alpha=1, beta=3, gamma=1, kappa=1))
        3.0
    """
    return float(max(p.alpha * d, p.beta * t, p.gamma * d + p.kappa * t))


def voi_says_justify(v: float, cost: float) -> bool:
    """Eq. 6.4: ``V(J) - C(J) > 0``."""
    return v - cost > 0.0


@dataclass(frozen=True)
class Assessment:
    """One turn's justification decision, with every number it was made from.

    Attributes:
        d, t, v, cost: Eq. 6.1, 6.5, 6.3 and C(J).
        e_system, e_human: The two expected rewards of Eq. 6.1.
        voi: What Eq. 6.4 says.
        justify: What the timing strategy decided.
        strategy: ``always``, ``every`` or ``voi``.
        reason: ``always``, ``interval``, ``off_interval``, ``voi_above_cost`` or ``voi_below_cost``.
    """

    d: float
    t: float
    v: float
    cost: float
    e_system: float
    e_human: float
    voi: bool
    justify: bool
    strategy: str
    reason: str

    def to_data(self) -> dict:
        r = lambda x: round(float(x), 4)  # noqa: E731 - four decimals keep logs readable and stable
        return {"D": r(self.d), "T": r(self.t), "V": r(self.v), "C": r(self.cost), "E_system": r(self.e_system),
                "E_human": r(self.e_human), "voi": self.voi, "justify": self.justify, "strategy": self.strategy,
                "reason": self.reason}


def assess(e_system: float, e_human: float, new_path: np.ndarray, old_path: np.ndarray, human: np.ndarray,
           turn: int, p: VOIParams) -> Assessment:
    """Compute D, T and V(J) and apply the timing strategy for ``turn`` (1-based).

    Example:
        >>> import numpy as np
        >>> a = assess(4.0, 1.0, np.array([[0, 0]]), np.array([[0, 0]]), np.array([0, 0]), 1, VOIParams(cost=2.0))
        >>> a.v, a.justify, a.reason
        (3.0, True, 'voi_above_cost')
    """
    d = reward_mismatch(e_system, e_human)
    t = path_mismatch(new_path, old_path, human, p.discount)
    v = value_of_justification(d, t, p)
    voi = voi_says_justify(v, p.cost)
    if p.timing == "always":
        justify, reason = True, "always"
    elif p.timing == "every":
        justify = turn % p.every == 0
        reason = "interval" if justify else "off_interval"
    else:
        justify, reason = voi, "voi_above_cost" if voi else "voi_below_cost"
    return Assessment(d, t, v, p.cost, float(e_system), float(e_human), voi, justify, p.timing, reason)
