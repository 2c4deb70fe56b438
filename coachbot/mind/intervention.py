"""RARE's social action: interrupt with a correction, or let the player go on (a one-step rule).

The thesis frames this as the decision of a RARE-POMDP. No POMDP is solved here: :func:`decide` is a
one-step (myopic) rule that compares the expected benefit of one correction *now* with the cost of
interrupting, under the current belief; it does not plan over future beliefs, later corrections or
the information a warning would reveal.

The coach's state is the world plus the player's comprehension C, of which it holds a belief b.
Its communicative action sets one comprehension feature (tells the player one factor). Following
Algorithm 1, the correction is chosen from the most likely comprehension h* = argmax b: among
the policies that know *one more* real factor than h*, pick the one whose forward rollout in the
true task is worth the most. The coach then interrupts when the expected benefit of that
correction over the belief,

    benefit = sum_h b(h) [ V(h + i*) - V_go_on(h) ],

exceeds the cost of interrupting (from the domain file), and the correction helps the most likely
comprehension itself by more than that cost (Algorithm 1's words describe h*'s route: if h* is
about to do fine, a warning would be false even when less likely comprehensions would gain). V is the true value of what a player
of comprehension h does next (domain-specific: the chance a re-chosen Sudoku block dooms the
board, times the cost of failing; the true return of a gridworld rollout); V_go_on is the value
of letting the player carry on (placing the staged block; following its own policy).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

#: values(hs) -> float [len(hs)]: the true value of what players of each comprehension do next.
ValueFn = Callable[[np.ndarray], np.ndarray]


@dataclass(frozen=True)
class Correction:
    """Algorithm 1's output before it is put into words.

    Attributes:
        factor: Index of the factor to tell the player (None if there is nothing to add).
        estimate: h*, the most likely comprehension.
        value_estimate: V(h*): what the player is expected to achieve as they are.
        value_corrected: V(h* + factor).
        candidates: V(h* + i) for every candidate factor i.
    """

    factor: int | None
    estimate: int
    value_estimate: float
    value_corrected: float
    candidates: dict[int, float] = field(default_factory=dict)


def best_correction(posterior: np.ndarray, real: list[int], values: ValueFn) -> Correction:
    """Algorithm 1: the single factor whose addition to the most likely comprehension helps most.

    This keeps the best candidate, correcting the inverted assignment of Algorithm 1's line 24
    (see the comment in the body and docs/rare.md).

    Ties go to the factor the belief thinks most likely missing, then to the lower index. When h*
    already knows every real factor, the candidates are the real factors it is most likely to
    lack under the whole belief (the player does something only a missing factor explains).

    Example:
        >>> post = np.array([0.1, 0.7, 0.1, 0.1])                 # most likely: knows factor 0 only
        >>> values = lambda hs: np.where(np.asarray(hs) & 2, 100.0, 10.0)
        >>> best_correction(post, [0, 1], values).factor
        1
    """
    h_star = int(np.argmax(posterior))
    n_bits = max(real, default=-1) + 1
    size = len(posterior)
    hs = np.arange(size)
    p_missing = {i: float(posterior[(hs >> i & 1) == 0].sum()) for i in real}
    cands = [i for i in real if not h_star >> i & 1]
    if not cands:
        cands = [i for i in sorted(real, key=lambda i: -p_missing[i]) if p_missing[i] > 0][:1]
    v_est = float(values(np.array([h_star]))[0])
    if not cands or n_bits == 0:
        return Correction(None, h_star, v_est, v_est)
    corrected = np.array([h_star | (1 << i) for i in cands])
    v = values(corrected)
    scores = {i: float(x) for i, x in zip(cands, v)}
    # A correction of the thesis's Algorithm 1, line 24. As printed, it reads
    #     if r_c > r_pi then r_c <- r_pi, pi_c <- pi
    # which assigns the wrong way round: the best return so far (r_pi) never rises, so every
    # candidate that beats the human's own return replaces pi_c and the *last* such candidate wins,
    # not the best. The intended update is r_pi <- r_c, pi_c <- pi, i.e. the arg max below
    # (docs/rare.md, "Algorithm 1, line 24").
    best = max(cands, key=lambda i: (round(scores[i], 9), p_missing[i], -i))
    return Correction(best, h_star, v_est, scores[best], scores)


@dataclass(frozen=True)
class Intervention:
    """The decision with every number behind it (recorded in the ``decision`` event).

    Attributes:
        speak: Interrupt now.
        reason: ``would_fail`` (speak); ``estimate_fine`` (the most likely comprehension's own next
            move is fine), ``benefit_below_cost``, ``nothing_to_correct``.
        correction: Algorithm 1's choice.
        benefit: Expected benefit of the correction over the belief.
        cost: The cost of interrupting.
        p_missing: P(the player lacks the chosen factor) under the belief.
    """

    speak: bool
    reason: str
    correction: Correction
    benefit: float
    cost: float
    p_missing: float

    def numbers(self) -> dict[str, Any]:
        c = self.correction
        return {"benefit": round(self.benefit, 4), "cost": self.cost, "p_missing": round(self.p_missing, 4),
                "estimate": c.estimate, "factor": c.factor, "value_estimate": round(c.value_estimate, 4),
                "value_corrected": round(c.value_corrected, 4),
                "candidates": {str(k): round(v, 4) for k, v in sorted(c.candidates.items())}}


def decide(posterior: np.ndarray, real: list[int], values: ValueFn, go_on: ValueFn, cost: float,
           *, min_mass: float = 1e-9) -> Intervention:
    """Decide whether to interrupt, by a one-step rule (no POMDP is solved; see the module docstring).

    Args:
        posterior: Belief over all hypotheses (bit masks index it).
        real: Indices of the real factors (only those can be taught).
        values: V(h) of what a player of comprehension h does next, after a correction.
        go_on: V_go_on(h): the value of letting a player of comprehension h carry on.
        cost: Cost of interrupting.
        min_mass: Hypotheses with less belief than this are left out of the expectation.

    Example:
        >>> post = np.array([0.0, 0.9, 0.0, 0.1])
        >>> values = lambda hs: np.where(np.asarray(hs) & 2, 0.0, -100.0)   # lacking factor 1 dooms
        >>> d = decide(post, [0, 1], values, lambda hs: np.full(len(hs), -100.0), cost=5.0)
        >>> d.speak, d.correction.factor, round(d.benefit)
        (True, 1, 100)
    """
    correction = best_correction(posterior, real, values)
    hs = np.arange(len(posterior))
    p_missing = 0.0 if correction.factor is None else float(posterior[(hs >> correction.factor & 1) == 0].sum())
    if correction.factor is None:
        return Intervention(False, "nothing_to_correct", correction, 0.0, cost, p_missing)
    keep = np.flatnonzero(posterior > min_mass)
    b = posterior[keep] / posterior[keep].sum()
    corrected = keep | (1 << correction.factor)
    benefit = float(b @ (values(corrected) - go_on(keep)))
    # Algorithm 1 describes what the *estimated* player is about to do; if that is fine, there
    # is nothing to say even when less likely comprehensions would gain (the words would be false).
    gain = correction.value_corrected - float(go_on(np.array([correction.estimate]))[0])
    if gain <= cost:
        return Intervention(False, "estimate_fine", correction, benefit, cost, p_missing)
    if benefit > cost:
        return Intervention(True, "would_fail", correction, benefit, cost, p_missing)
    return Intervention(False, "benefit_below_cost", correction, benefit, cost, p_missing)
