"""A prior over the grounded constraints from the explanation's scores, and its entropy (beyond the thesis).

The thesis ranks tree nodes by relevance (4.3.4) and walks them in that order. The ``bayes``
method (:mod:`~coachbot.parsec.bayes`) instead keeps a probability for every constraint (leaf)
and asks the question that is expected to end the search soonest. The prior
(:func:`bayes_prior`) is

    p_i ∝ base_i^β · exp(s_i / T),   then no mass on what cannot change the plan (:func:`rule_out`)

where s_i is the leaf's 4.3.4 score (a relation's own word counts even alone: "keep it
*level*"), ``base`` the tree's own prior (:func:`tree_prior`), and T and β are fitted by maximum
likelihood on the tuning explanations only (:func:`fit_prior`;
``coachbot eval parsec --explanations domains/tabletop/explanations.tsv --calibrate``). With no
evidence (guessing) every score is 0 and the prior is the tree's (β = 1), still without what
cannot change the plan. Constraints already applied (``skip``) get no mass.

The entropy H of the prior (in bits) bounds the expected number of yes/no questions of any
strategy from below, when the target is drawn from the prior: each answer carries at most one
bit. Value questions (a distance, an angle) come on top.

Example:
    >>> p = softmax_prior({"a": 2.0, "b": 0.0, "c": 0.0}, temperature=1.0)
    >>> round(p["a"], 3), round(p["b"], 3)
    (0.787, 0.107)
    >>> round(entropy_bits({"a": 0.5, "b": 0.25, "c": 0.25}), 3)
    1.5
    >>> fit_prior([Example({"a": 2.0, "b": 0.0}, "a"), Example({"a": 2.0, "b": 0.0}, "b")], (0.5, 1.0, 2.0, 4.0), (0.0,))
    (4.0, 0.0)
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

from coachbot.parsec.tree import ROOT, ParsecTree

#: Fitted on domains/tabletop/explanations.tsv (the tuning set) by :func:`fit_prior`, with the
#: prior as the method uses it (relation words alone count, the planner's test rules out):
#: ``coachbot eval parsec --explanations domains/tabletop/explanations.tsv --calibrate``; see
#: docs/parsec.md. Held-out sets were never used for it.
TEMPERATURE = 0.3
#: The weight of :func:`tree_prior` under the words (an exponent), fitted with the temperature: 0,
#: so once words match, the tree's own prior plays no part (it still is the prior of a guess).
BASE_WEIGHT = 0.0

#: The temperatures :func:`fit_prior` tries (a grid: the likelihood is flat near its best).
GRID = tuple(round(0.05 * k, 2) for k in range(2, 81))
#: The base weights it tries.
BASE_GRID = tuple(round(0.1 * k, 1) for k in range(0, 11))


def softmax_prior(scores: Mapping[str, float], temperature: float = TEMPERATURE,
                  skip: Iterable[str] = (), base: Mapping[str, float] | None = None,
                  base_weight: float = 1.0) -> dict[str, float]:
    """The softmax of ``scores`` (leaf id -> 4.3.4 score) at ``temperature``, without ``skip``.

    With ``base`` (e.g. :func:`tree_prior`), the result is ``base_i ** base_weight * exp(s_i / T)``
    normalised: the words' evidence on top of a base measure.

    Raises:
        ValueError: A temperature that is not positive, or nothing left after ``skip``.
    """
    if not temperature > 0:
        raise ValueError(f"the prior's temperature must be positive, got {temperature!r}")
    gone = set(skip)
    ids = [k for k in scores if k not in gone and (base is None or base.get(k, 0.0) > 0)]
    if not ids:
        raise ValueError("no constraint left for the prior")
    logit = {k: scores[k] / temperature + (base_weight * math.log(base[k]) if base is not None else 0.0) for k in ids}
    top = max(logit.values())
    w = {k: math.exp(v - top) for k, v in logit.items()}
    total = sum(w.values())
    return {k: v / total for k, v in w.items()}


def rule_out(prior: Mapping[str, float], possible: Iterable[str] | None) -> dict[str, float]:
    """``prior`` with no mass outside ``possible`` (renormalised); unchanged when ``possible`` is
    None or would leave nothing.

    ``possible`` are the constraints that could change the failing plan (the planner's test): one
    the plan already keeps, or that no plan can keep, cannot be the constraint that repairs it.

    Example:
        >>> rule_out({"a": 0.5, "b": 0.25, "c": 0.25}, {"b", "c"})
        {'a': 0.0, 'b': 0.5, 'c': 0.5}
    """
    if possible is None:
        return dict(prior)
    keep = set(possible)
    total = sum(v for k, v in prior.items() if k in keep)
    if total <= 0:
        return dict(prior)
    return {k: (v / total if k in keep else 0.0) for k, v in prior.items()}


def tree_prior(tree: ParsecTree) -> dict[str, float]:
    """Algorithm 6's own prior: where a walk from the root ends that takes each child with equal chance.

    A combination has several parents, so a leaf collects mass along every path to it. This is
    the prior a walk in tree order (the Tree method, and Tree-NLP when it is guessing) acts on;
    it favours constraints on parameters with few values (a person, a distance, an angle).
    """
    def depth(nid: str) -> float:
        node = tree.nodes[nid]
        return -1.0 if nid == ROOT else node.level + (0.5 if node.is_leaf else 0.0) + (0.25 if node.kind != "type" else 0)

    mass = dict.fromkeys(tree.nodes, 0.0)
    mass[ROOT] = 1.0
    for nid in sorted(tree.nodes, key=depth):  # every parent before its children
        kids = tree.children.get(nid, ())
        for kid in kids:
            mass[kid] += mass[nid] / len(kids)
    leaves = {nid: m for nid, m in mass.items() if tree.nodes[nid].is_leaf}
    total = sum(leaves.values())
    return {nid: m / total for nid, m in leaves.items()}


def entropy_bits(p: Mapping[str, float]) -> float:
    """Shannon entropy in bits of a distribution (zero entries count 0)."""
    return max(0.0, -sum(x * math.log2(x) for x in p.values() if x > 0))


@dataclass(frozen=True)
class Example:
    """One tuning explanation as the prior sees it: the leaves' scores, the target, and the rest of
    :func:`bayes_prior`'s input (``base`` the tree's prior, ``possible`` what could change the plan)."""

    scores: Mapping[str, float]
    target: str
    base: Mapping[str, float] | None = None
    guessing: bool = False
    possible: frozenset[str] | None = None


def bayes_prior(scores: Mapping[str, float], base: Mapping[str, float], *, guessing: bool,
                possible: Iterable[str] | None = None, skip: Iterable[str] = (),
                temperature: float = TEMPERATURE, base_weight: float = BASE_WEIGHT) -> dict[str, float]:
    """The ``bayes`` method's prior for one round: :func:`softmax_prior` of the leaves' ``scores``
    over ``base`` (with weight 1 and no scores when ``guessing``), then :func:`rule_out`."""
    leaf = {k: 0.0 if guessing else scores.get(k, 0.0) for k in base}
    return rule_out(softmax_prior(leaf, temperature, skip, base, 1.0 if guessing else base_weight), possible)


def log_likelihood(examples: Sequence[Example], temperature: float, base_weight: float = BASE_WEIGHT) -> float:
    """Sum over the examples of log p(target) under :func:`bayes_prior` (without a ``base``: the plain
    softmax)."""
    total = 0.0
    for e in examples:
        base = e.base if e.base is not None else dict.fromkeys(e.scores, 1.0)
        total += math.log(bayes_prior(e.scores, base, guessing=e.guessing, possible=e.possible,
                                      temperature=temperature, base_weight=base_weight)[e.target])
    return total


def fit_prior(examples: Sequence[Example], temperatures: Sequence[float] = GRID,
              base_weights: Sequence[float] = BASE_GRID) -> tuple[float, float]:
    """The (temperature, base weight) of the grids with the highest likelihood of the targets (the
    first of equals: the smallest base weight, then the largest temperature, the least committed)."""
    if not examples:
        raise ValueError("no examples to fit the prior on")
    return max(((t, b) for b in base_weights for t in temperatures),
               key=lambda tb: (round(log_likelihood(examples, *tb), 9), -tb[1], tb[0]))
