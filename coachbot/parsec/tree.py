"""Algorithm 6: the PARSEC tree of parameter types, parameter combinations and constraints.

The root's children are the zero-argument constraints and the parameter types S. Level 1 holds
the single values of P under their type; level i holds every combination of i distinct values
that grounds an i-element sub-multiset of some function's argument types, under each level i-1
combination it contains ("each parent node is a subset of its children"). A combination of i
values also carries, as leaves, every i-argument constraint it fully parameterises. A
combination has several parents, so the "tree" is a DAG; search code remembers what it asked.

Example:
    >>> from coachbot.parsec.vocabulary import Entry, Function, ParamType, Value, Vocabulary
    >>> e = Entry()
    >>> v = Vocabulary((Function("upright", ("objects",)), Function("above", ("objects", "objects"))),
    ...                (ParamType("objects", "an object", e),),
    ...                (Value("cup", "objects", "the cup", e), Value("bowl", "objects", "the bowl", e)))
    >>> t = build_tree(v)
    >>> t.children["root"], t.children["cup"]
    (('type:objects',), ('upright(cup)', 'cup+bowl'))
    >>> t.children["cup+bowl"]
    ('above(cup, bowl)', 'above(bowl, cup)')
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from itertools import combinations, permutations, product

import numpy as np

from coachbot.parsec.vocabulary import Constraint, Vocabulary

ROOT = "root"


@dataclass(frozen=True)
class Node:
    """A PARSEC tree node.

    Attributes:
        id: ``root``, ``type:<name>``, a combination ``cup+user`` (one value: ``cup``), or a
            constraint's signature ``upright(cup)``.
        kind: ``root``, ``type``, ``params`` or ``constraint`` (a leaf).
        level: Number of parameter values (types and zero-argument constraints: 0).
        type: The type of a ``type`` node.
        values: The values of a ``params`` node (domain order) or a constraint's arguments (call order).
        constraint: The leaf's constraint.
    """

    id: str
    kind: str
    level: int = 0
    type: str | None = None
    values: tuple[str, ...] = ()
    constraint: Constraint | None = None

    @property
    def is_leaf(self) -> bool:
        return self.kind == "constraint"

    def keys(self) -> tuple[str, ...]:
        """The dictionary keys of the node's parameters V (4.3.4); empty for the root."""
        if self.kind == "type":
            return (f"type:{self.type}",)
        return tuple(f"value:{v}" for v in self.values)


@dataclass(frozen=True)
class ParsecTree:
    """Nodes in creation order, each node's ordered children, and the leaves below each node."""

    nodes: dict[str, Node]
    children: dict[str, tuple[str, ...]]
    below: dict[str, frozenset[str]]

    def shuffled(self, rng: np.random.Generator) -> "ParsecTree":
        """A copy with every node's children in a random order (4.4.2's shuffle before ranking)."""
        kids = {}
        for nid in self.nodes:
            c = self.children.get(nid, ())
            kids[nid] = tuple(c[i] for i in rng.permutation(len(c))) if len(c) > 1 else c
        return ParsecTree(self.nodes, kids, self.below)

    def bfs(self) -> list[str]:
        """Every node but the root, breadth first (each once, at its first appearance)."""
        seen, order, queue = {ROOT}, [], deque([ROOT])
        while queue:
            for child in self.children.get(queue.popleft(), ()):
                if child not in seen:
                    seen.add(child)
                    order.append(child)
                    queue.append(child)
        return order

    def leaves(self) -> list[str]:
        """The constraints, depth first in child order (the Tree method's order of discovery)."""
        seen: set[str] = set()
        out: list[str] = []

        def walk(nid: str) -> None:
            for child in self.children.get(nid, ()):
                if child in seen:
                    continue
                seen.add(child)
                if self.nodes[child].is_leaf:
                    out.append(child)
                walk(child)

        walk(ROOT)
        return out


def build_tree(vocab: Vocabulary) -> ParsecTree:
    """Algorithm 6 (CreatePARSECTree) from the vocabulary's C, S and P; deterministic order."""
    order = {v.name: i for i, v in enumerate(vocab.values)}
    type_of = {v.name: v.type for v in vocab.values}
    nodes: dict[str, Node] = {ROOT: Node(ROOT, "root")}
    children: dict[str, list[str]] = {ROOT: []}

    def add(node: Node, parent: str) -> None:
        if node.id not in nodes:
            nodes[node.id] = node
            children[node.id] = []
        if node.id not in children[parent]:
            children[parent].append(node.id)

    for fn in vocab.functions:  # lines 5-8: zero-argument constraints hang from the root
        if not fn.args:
            add(Node(f"{fn.name}()", "constraint", constraint=Constraint(fn.name, ())), ROOT)
    prev: list[Node] = []
    for t in vocab.types:  # lines 10-13
        node = Node(f"type:{t.name}", "type", type=t.name)
        add(node, ROOT)
        prev.append(node)
    max_args = max((len(f.args) for f in vocab.functions), default=0)
    for i in range(1, max_args + 1):  # lines 14-27
        combos: dict[tuple[str, ...], None] = {}
        for fn in vocab.functions:
            for positions in combinations(range(len(fn.args)), i):
                pools = [vocab.values_of(fn.args[p]) for p in positions]
                for grounding in product(*pools):
                    names = [v.name for v in grounding]
                    if len(set(names)) == i:
                        combos.setdefault(tuple(sorted(names, key=order.__getitem__)), None)
        cur: list[Node] = []
        for combo in combos:
            node = Node("+".join(combo), "params", level=i, values=combo)
            nodes.setdefault(node.id, node)
            children.setdefault(node.id, [])
            cur.append(node)
            for p in prev:  # line 21: an edge from every parent the combination contains
                inside = (p.type == type_of[combo[0]]) if p.kind == "type" else set(p.values) <= set(combo)
                if inside:
                    add(node, p.id)
            for fn in vocab.functions:  # lines 22-26: the constraints this combination parameterises
                if len(fn.args) != i:
                    continue
                for args in permutations(combo):
                    if all(type_of[a] == t for a, t in zip(args, fn.args)):
                        c = Constraint(fn.name, tuple(args))
                        add(Node(c.signature, "constraint", level=i, values=c.args, constraint=c), node.id)
        prev = cur
    kids = {k: tuple(v) for k, v in children.items()}
    return ParsecTree(nodes, kids, _leaves_below(nodes, kids))


def _leaves_below(nodes: dict[str, Node], children: dict[str, tuple[str, ...]]) -> dict[str, frozenset[str]]:
    """For every node, the constraints (leaves) reachable from it, itself included if a leaf."""
    memo: dict[str, frozenset[str]] = {}

    def under(nid: str) -> frozenset[str]:
        got = memo.get(nid)
        if got is None:
            own = {nid} if nodes[nid].is_leaf else set()
            got = frozenset(own.union(*(under(c) for c in children.get(nid, ()))))
            memo[nid] = got
        return got

    for nid in nodes:
        under(nid)
    return memo
