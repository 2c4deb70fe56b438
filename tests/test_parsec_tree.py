"""PARSEC's tree (Algorithm 6) built from the tabletop domain files, and the vocabulary's constraint parsing."""

from collections import Counter

import numpy as np
import pytest

from coachbot.parsec.tree import ROOT, build_tree
from coachbot.parsec.vocabulary import Constraint, Entry, Function, ParamType, Value, Vocabulary, parse_call
from coachbot.paths import domains_dir
from coachbot.sim.tabletop.domain import load_tabletop

TASKS = ("handoff", "pouring", "cleaning")


def domain(task="handoff"):
    return load_tabletop(domains_dir() / "tabletop" / f"{task}.toml")


def test_the_issue_vocabulary_is_in_every_task_file():
    for task in TASKS:
        v = domain(task).vocabulary
        assert {f.name: f.args for f in v.functions} == {
            "upright": ("objects",), "above": ("objects", "objects"), "below": ("objects", "objects"),
            "min_distance": ("objects", "humans", "distance"), "max_tilt": ("objects", "angle")}
        assert [t.name for t in v.types] == ["objects", "humans", "distance", "angle"]
        assert {x.name for x in v.values_of("objects")} >= {"cup", "receptacle", "table", "laptop"}
        assert [x.name for x in v.values_of("humans")] == ["user"]
        assert v.type("distance").lifted and v.type("distance").unit == "cm"
        assert v.type("angle").lifted and v.type("angle").unit == "degrees"
    targets = {t: domain(t).target.signature for t in TASKS}
    assert targets == {"handoff": "upright(cup)", "pouring": "above(cup, receptacle)",
                       "cleaning": "min_distance(cup, user, distance)"}


def test_tree_levels_and_counts_from_the_domain_file():
    tree = build_tree(domain().vocabulary)
    kinds = Counter(n.kind for n in tree.nodes.values())
    # 4 objects and 1 human, 2 lifted placeholders; combinations of function argument sub-multisets.
    level = Counter(n.level for n in tree.nodes.values() if n.kind == "params")
    assert level == {1: 7, 2: 6 + 4 + 4 + 1 + 4, 3: 4}
    assert kinds["type"] == 4
    assert kinds["constraint"] == 4 + 12 + 12 + 4 + 4
    assert tree.children[ROOT] == ("type:objects", "type:humans", "type:distance", "type:angle")
    assert set(tree.children["type:objects"]) == {"cup", "receptacle", "table", "laptop"}
    assert tree.children["type:distance"] == ("distance",)


def test_every_parent_is_a_subset_of_its_children():
    tree = build_tree(domain().vocabulary)
    for nid, kids in tree.children.items():
        parent = tree.nodes[nid]
        for kid in kids:
            child = tree.nodes[kid]
            if parent.kind == "type":
                assert child.level == 1 and child.values[0] in {v.name for v in domain().vocabulary.values_of(parent.type)}
            elif parent.kind == "params":
                assert set(parent.values) <= set(child.values)
                assert child.level in (parent.level, parent.level + 1)
                if child.kind == "constraint":  # a leaf sits under the combination it fully parameterises
                    assert set(child.values) == set(parent.values)


def test_combinations_have_several_parents_and_leaves_are_unique():
    tree = build_tree(domain().vocabulary)
    parents = Counter(k for kids in tree.children.values() for k in kids)
    assert parents["cup+user+distance"] == 3  # cup+user, cup+distance, user+distance
    assert parents["cup+receptacle"] == 2
    leaves = [n for n in tree.nodes.values() if n.is_leaf]
    assert all(parents[n.id] == 1 for n in leaves)
    assert "above(cup, receptacle)" in tree.nodes and "above(receptacle, cup)" in tree.nodes
    assert "above(cup, cup)" not in tree.nodes  # values in a combination are distinct
    assert tree.below["cup+user"] == {"min_distance(cup, user, distance)"}
    assert tree.below["type:angle"] == {f"max_tilt({o}, angle)" for o in ("cup", "receptacle", "table", "laptop")}
    assert set(tree.leaves()) == {n.id for n in leaves}


def test_shuffle_permutes_children_only():
    tree = build_tree(domain().vocabulary)
    a = tree.shuffled(np.random.default_rng(1))
    b = tree.shuffled(np.random.default_rng(1))
    assert a.children == b.children
    assert any(a.children[k] != tree.children[k] for k in tree.children)
    assert all(sorted(a.children[k]) == sorted(tree.children[k]) for k in tree.children)
    assert set(a.bfs()) == set(tree.nodes) - {ROOT}


def test_zero_argument_functions_hang_from_the_root():
    e = Entry()
    v = Vocabulary((Function("stop", ()), Function("upright", ("objects",))), (ParamType("objects", "", e),),
                   (Value("cup", "objects", "", e),))
    tree = build_tree(v)
    assert tree.children[ROOT] == ("stop()", "type:objects")
    assert tree.nodes["stop()"].keys() == ()


def test_vocabulary_parses_and_checks_constraints():
    v = domain().vocabulary
    assert v.constraint("above(cup, receptacle)") == Constraint("above", ("cup", "receptacle"))
    for bad, needle in [("fly(cup)", "unknown constraint function"), ("upright(cup, table)", "takes 1"),
                        ("upright(user)", "type 'humans'"), ("upright(spoon)", "unknown value")]:
        with pytest.raises(ValueError, match=needle):
            v.constraint(bad)
    assert parse_call(" max_tilt( cup ,angle ) ") == ("max_tilt", ("cup", "angle"))
    c = v.constraint("min_distance(cup, user, distance)").grounded(2, 40)
    assert c.describe(v.units()) == "min_distance(cup, user, 40 cm)" and c.signature.endswith("distance)")
