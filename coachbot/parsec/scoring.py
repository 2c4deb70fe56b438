"""Node relevance (thesis 4.3.4): how much a tree node's parameters match the explanation.

For a node whose parameters V have the values v_i from feedback processing,

    score = sum(v_i) + prod(v_i) / |V|

The sum rewards nodes with more matching parameters; the product, discounted by |V|, rewards
nodes whose parameters all match without pulling the search too deep on thin evidence. When
the score is 0 and |V| = 1 it becomes a small epsilon, so with no evidence the nodes near the
top of the tree come first. The root and zero-argument constraints (|V| = 0) score 0.

Example:
    >>> node_score([1.0, 0.5], 0.01)
    1.75
    >>> node_score([0.0], 0.01), node_score([0.0, 0.0], 0.01)
    (0.01, 0.0)
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from coachbot.parsec.language import Evidence
from coachbot.parsec.tree import ParsecTree


def node_score(values: Sequence[float], epsilon: float) -> float:
    """The 4.3.4 score of a node whose parameters have ``values``, with the epsilon rule."""
    if not values:
        return 0.0
    score = sum(values) + math.prod(values) / len(values)
    if score == 0.0 and len(values) == 1:
        return epsilon
    return score


def score_tree(tree: ParsecTree, evidence: Evidence, epsilon: float) -> dict[str, float]:
    """ScoreTree: every node's score (the root included, at 0)."""
    return {nid: node_score([evidence.value(k) for k in node.keys()], epsilon) for nid, node in tree.nodes.items()}


def ranked(ids: Sequence[str], scores: dict[str, float]) -> list[str]:
    """``ids`` by descending score; equal scores keep their given (shuffled) order."""
    return sorted(ids, key=lambda nid: -scores[nid])
