"""Node relevance (thesis 4.3.4): how much a tree node's parameters match the explanation.

For a node whose parameters V have the values v_i from feedback processing,

    score = sum(v_i) + prod(v_i) / |V|

The sum rewards nodes with more matching parameters; the product, discounted by |V|, rewards
nodes whose parameters all match without pulling the search too deep on thin evidence. When
the score is 0 and |V| = 1 it becomes a small epsilon, so with no evidence the nodes near the
top of the tree come first. The root and zero-argument constraints (|V| = 0) score 0.

Three choices beyond the thesis text, all in :func:`score_tree`:

- A leaf (a constraint) has the same parameters as the combination above it, so by the formula
  alone it always ties with its parent. When the explanation names the relation itself
  ("keep it *level*", "*over* the bowl"), that word's value v_f is added to the leaf's sum:
  ``score = sum(v) + v_f + prod(v)/|V|``. The leaf then ranks above its parent and is asked
  directly (the NLP method's advantage on a specific explanation); without such a word the
  scores are the thesis's and the tie keeps tree order, parent first (the tree's advantage on a
  vague one). v_f stays out of the product, which is about confidence in the parameters, and
  counts only for a leaf some of whose parameters the explanation names: "over" alone ("hand it
  over") must not send the search to the twelve ``above`` constraints ahead of the tree's top.
- The epsilon goes to inner nodes only (types and single values): it exists so that "the nodes
  near the top of the tree" come first, and a one-argument constraint such as
  ``upright(laptop)`` is a leaf, not the top of the tree.
- A type with a single value passes its v down to that value: "the person" can only be the user
  (the search already enters such a value without asking once its type is confirmed).

Example:
    >>> node_score([1.0, 0.5], 0.01)
    1.75
    >>> node_score([0.0], 0.01), node_score([0.0, 0.0], 0.01)
    (0.01, 0.0)
    >>> node_score([1.0], 0.01, function=1.0)  # "keep the cup upright": upright(cup) above "the cup" (2.0)
    3.0
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from coachbot.parsec.language import Evidence
from coachbot.parsec.tree import ParsecTree


def node_score(values: Sequence[float], epsilon: float, function: float = 0.0) -> float:
    """The 4.3.4 score of a node whose parameters have ``values``, with the epsilon rule.

    Args:
        values: v_i of the node's parameters V.
        epsilon: Given when the score is 0 and |V| = 1 (pass 0 for no epsilon).
        function: v_f of a leaf's function words (0 for inner nodes), added to the sum.
    """
    if not values:
        return function
    score = sum(values) + function + math.prod(values) / len(values)
    if score == 0.0 and len(values) == 1:
        return epsilon
    return score


def score_tree(tree: ParsecTree, evidence: Evidence, epsilon: float, relations_alone: bool = False) -> dict[str, float]:
    """ScoreTree: every node's score (the root included, at 0); see the module docstring.

    ``relations_alone`` (the ``bayes`` prior, beyond the thesis): a relation word counts for a
    constraint even when none of its parameters is named ("keep it *vertical*"). A ranking must
    not start from such a word, but a prior can: it spreads the word's weight over every
    constraint of the relation, and the question chosen from it is about information, not order.
    """
    # a type with one value: naming the type ("the person") names that value (the user)
    only = {f"value:{kids[0]}": nid for nid, node in tree.nodes.items() if node.kind == "type"
            and len(kids := tree.children.get(nid, ())) == 1}

    def value(key: str) -> float:
        return max(evidence.value(key), evidence.value(only[key])) if key in only else evidence.value(key)

    out = {}
    for nid, node in tree.nodes.items():
        values = [value(k) for k in node.keys()]
        if node.is_leaf and node.constraint is not None:
            named = relations_alone or any(v > 0 for v in values)  # refines named things, never starts a search
            out[nid] = node_score(values, 0.0, evidence.function_value(node.constraint.function) if named else 0.0)
        else:
            out[nid] = node_score(values, epsilon)
    return out


def ranked(ids: Sequence[str], scores: dict[str, float]) -> list[str]:
    """``ids`` by descending score; equal scores keep their given (shuffled) order."""
    return sorted(ids, key=lambda nid: -scores[nid])
