"""Algorithm 5 (AskQuestion) and the ranked walk of Algorithm 4 lines 8-12, as a generator.

:class:`Search` yields :class:`Confirm` questions and receives ``YES``, ``NO`` or ``UNSURE``; it
returns the confirmed constraint (a leaf), or None when nothing was confirmed. The three
methods of 4.4.1 differ only in the order of the walk:

- ``tree``: the root's children and then every node's children in tree order (depth first);
- ``tree-nlp`` (PARSEC): every node, best score first, each explored with its children best
  score first; with no evidence at all it falls back to tree order (it is guessing);
- ``nlp``: the leaves alone, best score first.

Answers are remembered for the rest of the round, and used the same way by every method: a
node is not asked twice (a combination has several parents); a "no" rules out every node that
contains what was rejected ("no" to the cup rules out "the cup and the user"); a node whose
parameters are all implied by earlier "yes" answers is entered without asking ("yes" to
"a distance" implies the one distance value); and a node below which only one constraint is
still possible is asked as that constraint (its "yes" could only lead there, its "no" would only
rule that out). "I don't know" is not a "no": an inner node is entered as if confirmed (its
children are easier questions), a leaf is put aside and asked again once the walk is over.

Ties (beyond the thesis, which leaves equal scores in their shuffled order): given ``useful``, the
constraints that could change the robot's plan (see
:meth:`~coachbot.sim.tabletop.skills.TabletopTask.useless`), a ranking method asks nodes
below which such a constraint is still open before equally scored nodes below which none is,
deciding again after every answer (a "no" can leave a node nothing useful below it). Scores
still decide everything else; the tree method, and a guess (nothing matched), do not rank.
"""

from __future__ import annotations

from collections.abc import Generator, Iterator
from dataclasses import dataclass
from itertools import takewhile
from typing import cast

from coachbot.parsec.scoring import ranked
from coachbot.parsec.tree import ROOT, Node, ParsecTree
from coachbot.parsec.vocabulary import Constraint, Vocabulary

YES, NO, UNSURE = "yes", "no", "unsure"
#: The thesis's three methods (4.4.1), walked by :class:`Search`.
THESIS_METHODS = ("tree-nlp", "tree", "nlp")
#: Every method: ``bayes`` (ours, :mod:`coachbot.parsec.bayes`, the best on every task) first.
METHODS = ("bayes", *THESIS_METHODS)


@dataclass(frozen=True)
class Confirm:
    """AskUser(node.parameters) (Alg. 5 line 3): send back ``YES``, ``NO`` or ``UNSURE``.

    Attributes:
        node: The node asked about.
        score: Its relevance score (None for the tree method, which does not rank).
        again: A leaf the user was unsure about, asked once more at the end of the walk.
        probability: The ``bayes`` method's probability that the answer is yes (None for the others).
    """

    node: Node
    score: float | None
    again: bool = False
    probability: float | None = None


class Search:
    """One round's walk over the tree for one explanation's scores.

    Args:
        tree: The (shuffled) PARSEC tree.
        vocab: Its vocabulary (for types with a single value).
        scores: Node scores from :func:`~coachbot.parsec.scoring.score_tree`.
        method: One of :data:`THESIS_METHODS`.
        guessing: The explanation matched nothing: rank in tree order.
        skip: Leaves not to offer (constraints already applied that have no number to change).
        useful: Leaves that could change the plan, to break ties in their favour (None: no such
            tie-break, the thesis's order).
    """

    def __init__(self, tree: ParsecTree, vocab: Vocabulary, scores: dict[str, float], method: str,
                 guessing: bool, skip: frozenset[str] = frozenset(), useful: frozenset[str] | None = None):
        if method not in THESIS_METHODS:
            raise ValueError(f"unknown PARSEC method {method!r}; expected one of {', '.join(THESIS_METHODS)}")
        self.tree, self.scores, self.method = tree, scores, method
        self.ordered = method != "tree" and not guessing
        self.skip = skip
        self.useful = useful
        self.type_of = {v.name: v.type for v in vocab.values}
        self.single = {t.name for t in vocab.types if len(vocab.values_of(t.name)) == 1}
        self.answered: dict[str, str] = {}
        self.explored: set[str] = set()
        self.rejected: list[Node] = []
        self.yes_types: set[str] = set()
        self.yes_values: set[str] = set()
        self.deferred: list[str] = []

    def in_order(self, ids) -> Iterator[str]:
        """``ids`` best first (given order when not ranking), each ranked among those left when it
        is reached: answers change which nodes can still change the plan, so with ``useful`` the
        remaining ties are broken again after every answer. Without it this is the sorted order."""
        left = list(ids)
        while left:
            if self.ordered:
                order = ranked(left, self.scores)
                nid = order[0]
                if self.useful is not None:  # the first of the tied nodes that could change the plan
                    tied = takewhile(lambda n: self.scores[n] == self.scores[order[0]], order)
                    nid = next((n for n in tied if self.could_change(n)), order[0])
                left.remove(nid)
            else:
                nid = left.pop(0)
            yield nid

    def candidates(self) -> list[str]:
        """Algorithm 4 line 8's ``rankedTree`` before ranking: the nodes AskQuestion starts from."""
        if self.method == "nlp":
            return self.tree.leaves()
        if not self.ordered:
            return list(self.tree.children[ROOT])
        return self.tree.bfs()

    def run(self) -> Generator[Confirm, str, Constraint | None]:
        for nid in self.in_order(self.candidates()):
            found = yield from self.ask(nid)
            if found is not None:
                return found
        for nid in self.deferred:  # leaves answered "I don't know", once more
            node = self.tree.nodes[nid]
            if self.ruled_out(node):
                continue
            answer = yield Confirm(node, self._score(nid), again=True)
            if answer == YES:
                return node.constraint
            if answer == NO:
                self.rejected.append(node)
        return None

    def ask(self, nid: str) -> Generator[Confirm, str, Constraint | None]:
        """Algorithm 5, recursive: ask about ``nid``; on yes, search its children in order."""
        node = self.tree.nodes[nid]
        if nid in self.explored or nid in self.answered or nid in self.skip or self.ruled_out(node):
            return None
        if not node.is_leaf:
            live = [leaf for leaf in self.tree.below[nid] if self.open(leaf)]
            if len(live) <= 1:
                self.explored.add(nid)
                return (yield from self.ask(live[0])) if live else None
        if not node.is_leaf and self.implied(node):
            answer = YES
        else:
            answer = yield Confirm(node, self._score(nid))
            self.answered[nid] = answer
        if answer == NO:
            self.rejected.append(node)
            return None
        if node.is_leaf:
            if answer == YES:
                return node.constraint
            self.deferred.append(nid)
            return None
        if answer == YES:
            if node.kind == "type":
                self.yes_types.add(cast(str, node.type))  # a type node names its type
            else:
                self.yes_values.update(node.values)
        self.explored.add(nid)
        for child in self.in_order(self.tree.children.get(nid, ())):
            found = yield from self.ask(child)
            if found is not None:
                return found
        return None

    # ------------------------------------------------------------------ what answers imply
    def open(self, leaf: str) -> bool:
        """A constraint that may still be the answer: not asked, not skipped, not ruled out."""
        return leaf not in self.answered and leaf not in self.skip and not self.ruled_out(self.tree.nodes[leaf])

    def could_change(self, nid: str) -> bool:
        """Some constraint that could change the plan is still open at or below ``nid``."""
        useful = self.useful or frozenset()
        return any(leaf in useful and self.open(leaf) for leaf in self.tree.below[nid])

    def ruled_out(self, node: Node) -> bool:
        """Some earlier "no" is contained in ``node``."""
        for r in self.rejected:
            if r.is_leaf:
                if r.id == node.id:
                    return True
            elif r.kind == "type":
                if node.type == r.type or any(self.type_of[v] == r.type for v in node.values):
                    return True
            elif node.kind != "type" and set(r.values) <= set(node.values):
                return True
        return False

    def implied(self, node: Node) -> bool:
        """Every parameter of ``node`` already follows from "yes" answers."""
        if node.kind == "type":
            return node.type in self.yes_types or any(self.type_of[v] == node.type for v in self.yes_values)
        if node.kind != "params":
            return False
        return all(v in self.yes_values or (self.type_of[v] in self.yes_types and self.type_of[v] in self.single)
                   for v in node.values)

    def _score(self, nid: str) -> float | None:
        return self.scores.get(nid) if self.method != "tree" else None
