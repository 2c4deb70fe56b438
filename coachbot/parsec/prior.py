"""A prior over the grounded constraints from the explanation's scores, and its entropy (beyond the thesis).

The thesis ranks tree nodes by relevance (4.3.4) and walks them in that order. The ``bayes``
method (:mod:`~coachbot.parsec.bayes`) instead keeps a probability for every constraint (leaf)
and asks the question that is expected to end the search soonest. The prior is a softmax of the
leaves' 4.3.4 scores,

    p_i = exp(s_i / T) / sum_j exp(s_j / T)

with one temperature T fitted by maximum likelihood on the tuning explanations only
(``coachbot eval parsec --explanations domains/tabletop/explanations.tsv --calibrate``). With no
evidence every score is 0 and the prior is uniform. Constraints already applied (``skip``) get
no mass.

The entropy H of the prior (in bits) bounds the expected number of yes/no questions of any
strategy from below, when the target is drawn from the prior: each answer carries at most one
bit. Value questions (a distance, an angle) come on top.

Example:
    >>> p = softmax_prior({"a": 2.0, "b": 0.0, "c": 0.0}, temperature=1.0)
    >>> round(p["a"], 3), round(p["b"], 3)
    (0.787, 0.107)
    >>> round(entropy_bits({"a": 0.5, "b": 0.25, "c": 0.25}), 3)
    1.5
    >>> round(fit_temperature([({"a": 2.0, "b": 0.0}, "a"), ({"a": 2.0, "b": 0.0}, "b")], (0.5, 1.0, 2.0, 4.0)), 1)
    4.0
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence

from coachbot.parsec.tree import ROOT, ParsecTree

#: Fitted on domains/tabletop/explanations.tsv (the tuning set) by :func:`fit_temperature`; see
#: docs/tabletop.md, "The bayes method". Held-out sets were never used for it.
TEMPERATURE = 0.4
#: The weight of :func:`tree_prior` under the words (an exponent), fitted with the temperature.
BASE_WEIGHT = 0.2

#: The temperatures :func:`fit_temperature` tries (a grid: the likelihood is flat near its best).
GRID = tuple(round(0.05 * k, 2) for k in range(2, 81))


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


def log_likelihood(examples: Sequence[tuple[Mapping[str, float], str]], temperature: float) -> float:
    """Sum over (leaf scores, target leaf) of log p(target) under :func:`softmax_prior`."""
    return sum(math.log(softmax_prior(scores, temperature)[target]) for scores, target in examples)


def fit_temperature(examples: Sequence[tuple[Mapping[str, float], str]], grid: Sequence[float] = GRID) -> float:
    """The temperature of ``grid`` with the highest likelihood of the targets (first of equals)."""
    if not examples:
        raise ValueError("no examples to fit the temperature on")
    return max(grid, key=lambda t: (log_likelihood(examples, t), -t))
