"""The ``bayes`` method (beyond the thesis): ask the yes/no question expected to end the search soonest.

Tree-NLP walks Algorithm 6's tree from its best-scored nodes down, so a specific explanation
still confirms a combination before its constraint, and NLP asks leaves only, which is hopeless
on a vague explanation. Here every constraint (leaf) has a probability, the prior of
:mod:`~coachbot.parsec.prior`, and any node of the tree may be asked: the root's types, values,
combinations, or a constraint itself. A node's "yes" restricts the search to the constraints
below it, a "no" removes them; a question is ended by a "yes" to a constraint.

The question asked is the one that minimises the expected number of questions still to come,
estimated one step ahead with ``H + 1`` questions for a set of entropy H (each answer brings at
most a bit, and a last "yes" to a constraint is always needed). With P the probability of "yes",
that is

    E[questions | ask n] = 1 + P (H_yes + 1) + (1 - P) (H_no + 1) = 2 + H - h(P)

for an inner node (h the binary entropy; the chain rule gives P H_yes + (1-P) H_no = H - h(P)),
and ``2 + H - h(P) - P`` for a constraint, whose "yes" ends the search. So the choice is the
node with the largest ``h(P)``, plus ``P`` for a constraint: greedy information gain, with a
bonus for a question that can end it all. Equal values: first a node below which a constraint
that could change the plan is open (``useful``, as for the other methods), then tree order (the
shuffled tree's breadth-first order, so the thesis's shuffle decides the rest).

Answers, as in :mod:`~coachbot.parsec.search`: a node whose constraints are all ruled out, or
all still possible (no information), is never asked; "I don't know" changes no probability,
and the node is not asked again (a constraint the user was unsure about is asked once more at
the end, if it is still possible). Several missing constraints: ``rejected`` carries the
rounds' "no" answers over to the next round (a "no" says no missing constraint is below the
node, which stays true once one of them is added), while "yes" answers are forgotten.

Example (one object type with two values, and two functions):
    >>> from coachbot.parsec.vocabulary import Entry, Function, ParamType, Value, Vocabulary
    >>> from coachbot.parsec.tree import build_tree
    >>> e = Entry()
    >>> v = Vocabulary((Function("upright", ("objects",)), Function("above", ("objects", "objects"))),
    ...                (ParamType("objects", "an object", e),),
    ...                (Value("cup", "objects", "the cup", e), Value("bowl", "objects", "the bowl", e)))
    >>> t = build_tree(v)
    >>> prior = {"upright(cup)": 0.7, "upright(bowl)": 0.1, "above(cup, bowl)": 0.1, "above(bowl, cup)": 0.1}
    >>> s = BayesSearch(t, prior)
    >>> s.choose()   # likely enough to be asked at once
    'upright(cup)'
    >>> s.update("upright(cup)", "no")
    >>> sorted(round(x, 2) for x in s.posterior().values())
    [0.33, 0.33, 0.33]
"""

from __future__ import annotations

import math
from collections.abc import Generator, Mapping

from coachbot.parsec.search import NO, UNSURE, YES, Confirm
from coachbot.parsec.tree import ROOT, ParsecTree
from coachbot.parsec.vocabulary import Constraint

#: Values of the question criterion closer than this are equal (then ties decide).
_TIE = 1e-9


def binary_entropy(p: float) -> float:
    """h(p) in bits."""
    if p <= 0.0 or p >= 1.0:
        return 0.0
    return -(p * math.log2(p) + (1 - p) * math.log2(1 - p))


class BayesSearch:
    """One round of the ``bayes`` method over ``tree`` with a prior over its leaves.

    Args:
        tree: The (shuffled) PARSEC tree; its breadth-first order breaks exact ties.
        prior: Leaf id -> probability (leaves left out have none: skipped or ruled out).
        scores: Node scores, reported with each question (the "why?" of the session).
        useful: Leaves that could change the plan, preferred among equal questions (None: none).
        rejected: Node ids answered "no" in earlier rounds; extended with this round's.
    """

    def __init__(self, tree: ParsecTree, prior: Mapping[str, float], scores: Mapping[str, float] | None = None,
                 useful: frozenset[str] | None = None, rejected: set[str] | None = None):
        self.tree = tree
        self.scores = scores or {}
        self.useful = useful
        self.rejected = rejected if rejected is not None else set()
        self.order = [n for n in tree.bfs()]
        out = set().union(*(tree.below[n] for n in self.rejected)) if self.rejected else set()
        self.alive: dict[str, float] = {k: p for k, p in prior.items() if p > 0 and k not in out}
        self.asked: set[str] = set()
        self.unsure_sets: list[tuple[frozenset[str], int]] = []  # (yes-set, how many were possible then)
        self.deferred: list[str] = []

    # ------------------------------------------------------------------ the posterior
    def posterior(self) -> dict[str, float]:
        """The leaves still possible, with their probabilities given the answers so far."""
        total = sum(self.alive.values())
        return {k: p / total for k, p in self.alive.items()} if total > 0 else {}

    def update(self, nid: str, answer: str) -> None:
        """Take ``answer`` to the question about node ``nid`` into the posterior."""
        self.asked.add(nid)
        below = self.tree.below[nid]
        if answer == YES:
            self.alive = {k: p for k, p in self.alive.items() if k in below}
        elif answer == NO:
            self.rejected.add(nid)
            self.alive = {k: p for k, p in self.alive.items() if k not in below}
        elif answer == UNSURE:
            self.unsure_sets.append((frozenset(below) & frozenset(self.alive), len(self.alive)))
            if self.tree.nodes[nid].is_leaf and nid in self.alive and nid not in self.deferred:
                self.deferred.append(nid)
        else:
            raise ValueError(f"an answer is yes, no or unsure, got {answer!r}")

    # ------------------------------------------------------------------ the question
    def candidates(self) -> dict[frozenset[str], str]:
        """Each distinct informative yes-set with the node that asks it (a lone leaf asks itself).

        What the user was not sure about is not offered again until other answers have narrowed
        the search (then a constraint they were unsure of may come back, once: ``again``).
        """
        alive = frozenset(self.alive)
        seen: dict[frozenset[str], str] = {}
        for nid in self.order:
            if nid == ROOT or (nid in self.asked and not self._again(nid)):
                continue
            ys = self.tree.below[nid] & alive
            if not ys or ys in seen or any(ys == u & alive and n == len(alive) for u, n in self.unsure_sets):
                continue
            if len(ys) == 1:
                leaf = next(iter(ys))
                if leaf in self.asked and not self._again(leaf):
                    continue
                seen[ys] = leaf
            elif ys != alive:
                seen[ys] = nid
        return seen

    def _again(self, nid: str) -> bool:
        """A constraint answered "not sure", not yet asked again, with fewer possible since."""
        return nid in self.deferred and any(n > len(self.alive) for u, n in self.unsure_sets if nid in u)

    def value(self, ys: frozenset[str]) -> float:
        """The question criterion: h(P(yes)), plus P(yes) when "yes" names one constraint."""
        total = sum(self.alive.values())
        p = sum(self.alive[k] for k in ys) / total
        return binary_entropy(p) + (p if len(ys) == 1 else 0.0)

    def choose(self) -> str | None:
        """The node to ask next (None: no informative question is left)."""
        best: tuple[float, int, int] | None = None
        pick = None
        rank = {n: i for i, n in enumerate(self.order)}
        for ys, nid in self.candidates().items():
            v = round(self.value(ys) / _TIE) * _TIE
            useful = 1 if self.useful is not None and any(k in self.useful for k in ys) else 0
            key = (v, useful, -rank.get(nid, 0))
            if best is None or key > best:
                best, pick = key, nid
        return pick

    # ------------------------------------------------------------------ the walk
    def run(self) -> Generator[Confirm, str, Constraint | None]:
        """Yield questions until a constraint is confirmed (returned) or none is left (None)."""
        while self.alive:
            nid = self.choose()
            if nid is None:
                break
            again = nid in self.deferred
            if again:
                self.deferred.remove(nid)
            answer = yield self._confirm(nid, again=again)
            self.update(nid, answer)
            node = self.tree.nodes[nid]
            if answer == YES and node.is_leaf:
                return node.constraint
        for nid in self.deferred:  # leaves answered "I don't know", once more, if still possible
            if nid not in self.alive:
                continue
            answer = yield self._confirm(nid, again=True)
            if answer == YES:
                return self.tree.nodes[nid].constraint
            if answer == NO:
                self.update(nid, NO)
        return None

    def _confirm(self, nid: str, again: bool = False) -> Confirm:
        post = self.posterior()
        p = sum(post.get(k, 0.0) for k in self.tree.below[nid])
        shown = 1.0 if p >= 1.0 else min(round(p, 4), 0.9999)  # 1 only when nothing else is left
        return Confirm(self.tree.nodes[nid], self.scores.get(nid), again=again, probability=shown)
