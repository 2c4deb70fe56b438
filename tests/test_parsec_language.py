"""Feedback processing (4.3.3), node scoring with the epsilon rule (4.3.4), and cached Wu-Palmer similarity."""

import os

import pytest
from numpy.testing import assert_allclose

from coachbot.parsec.language import Evidence, FeedbackProcessor, LanguageSettings, Match
from coachbot.parsec.scoring import node_score, ranked, score_tree
from coachbot.parsec.tree import build_tree
from coachbot.parsec.vocabulary import Entry, Function, ParamType, Value, Vocabulary
from coachbot.sim.tabletop.repair import shared_similarity
from coachbot.wordnet_setup import truthy

E = Entry


def hand_vocab():
    return Vocabulary(
        (Function("upright", ("objects",)), Function("min_distance", ("objects", "humans", "distance"))),
        (ParamType("objects", "an object", E(("object",))), ParamType("humans", "a person", E(("person",))),
         ParamType("distance", "a distance", E(("close", "far")), lifted=True, unit="cm", minimum=1, maximum=100)),
        (Value("cup", "objects", "the cup", E(("cup", "mug"), ("cup.n.01",))),
         Value("table", "objects", "the table", E(("table",), ("table.n.02",))),
         Value("user", "humans", "you", E(("me", "user"))),
         Value("distance", "distance", "a distance", E(("close", "far")), lifted=True)))


def evidence(values):
    return Evidence("", (), {k: Match(v) for k, v in values.items()}, False)


def test_score_formula_and_epsilon_rule_by_hand():
    # V = [1, 0.5]: 1.5 + (1 * 0.5) / 2
    assert node_score([1.0, 0.5], 0.01) == 1.75
    # V = [1, 1, 1]: 3 + 1/3
    assert_allclose(node_score([1.0, 1.0, 1.0], 0.01), 10 / 3)
    # one parameter, no evidence: epsilon; two parameters, no evidence: 0; no parameters: 0
    assert node_score([0.0], 0.05) == 0.05
    assert node_score([0.0, 0.0], 0.05) == 0.0
    assert node_score([], 0.05) == 0.0
    # a zero kills the product but not the sum
    assert node_score([0.9, 0.0], 0.01) == 0.9


def test_score_tree_on_a_hand_example():
    tree = build_tree(hand_vocab())
    s = score_tree(tree, evidence({"value:cup": 1.0, "value:distance": 0.5, "type:distance": 0.5}), 0.01)
    assert s["cup"] == 2.0                      # 1 + 1/1
    assert s["upright(cup)"] == 2.0
    assert s["cup+distance"] == 1.75            # 1.5 + 0.5/2
    assert_allclose(s["cup+user+distance"], 1.5)  # 1.5 + 0/3
    assert s["type:humans"] == 0.01 and s["user"] == 0.01 and s["table"] == 0.01  # epsilon
    assert s["table+user"] == 0.0
    assert s["type:distance"] == 1.0
    assert ranked(["table", "cup+distance", "cup", "upright(cup)"], s) == ["cup", "upright(cup)", "cup+distance", "table"]


def test_exact_matches_use_lemmas_and_stems_without_wordnet():
    p = FeedbackProcessor(hand_vocab(), LanguageSettings(ignore=frozenset({"the", "me"})))
    ev = p.process("You came too close to me with the mugs")
    assert ev.values["value:cup"] == Match(1.0, "mugs", "exact")
    assert ev.value("value:user") == 1.0  # "me" is ignored for similarity only, never for exact matches
    assert ev.value("type:distance") == 1.0 and ev.value("value:table") == 0.0
    assert not ev.wordnet and ev.informative
    assert not p.process("").informative and not p.process("blorp zzz!!").informative


needs_wordnet = pytest.mark.skipif(shared_similarity()[0] is None and not truthy(os.environ.get("CI")),
                                   reason="WordNet is not installed (CI requires it)")


@needs_wordnet
def test_wordnet_is_available_in_ci():
    sim, message = shared_similarity()
    assert sim is not None, message


@needs_wordnet
def test_similarity_words_floor_and_exact_claims():
    sim, _ = shared_similarity()
    vocab = hand_vocab()
    p = FeedbackProcessor(vocab, LanguageSettings(similarity_floor=0.8), sim)
    ev = p.process("keep the beaker away from the desk")
    assert ev.values["value:cup"].how == "similar" and ev.values["value:cup"].word == "beaker"
    assert_allclose(ev.value("value:cup"), sim.words("beaker", "cup.n.01"))
    assert ev.values["value:table"].word == "desk" and ev.value("value:table") > 0.9
    # "cup" is an exact word of the cup: with exact_claims it is not also a similar word for the table
    claims = FeedbackProcessor(vocab, LanguageSettings(similarity_floor=0.5), sim).process("the cup")
    loose = FeedbackProcessor(vocab, LanguageSettings(similarity_floor=0.5, exact_claims=False), sim).process("the cup")
    assert claims.value("value:table") == 0.0 < loose.value("value:table")
    # below the floor counts as nothing
    high = FeedbackProcessor(vocab, LanguageSettings(similarity_floor=0.99), sim).process("keep the beaker away")
    assert high.value("value:cup") == 0.0


@needs_wordnet
def test_cached_wu_palmer_equals_nltk():
    sim, _ = shared_similarity()
    wn = sim.wordnet
    words = ["cup", "mug", "bowl", "table", "person", "tilt", "spill", "pour", "close", "laptop", "run", "keep"]
    synsets = [s for w in words for s in wn.synsets(w)][:80]
    for a in synsets[::3]:
        for b in synsets[1::4]:
            want = a.wup_similarity(b)
            got = sim.synsets(a, b)
            assert (want is None) == (got is None)
            if want is not None:
                assert abs(want - got) < 1e-12, (a, b)
    assert sim.words("desk", "table.n.02") > sim.words("desk", "table.n.01")
    assert sim.unknown_senses(["table.n.02", "table.n.99", "cup"]) == ["table.n.99"]


@needs_wordnet
def test_unknown_wordnet_sense_in_a_task_file_is_a_domain_error(tmp_path):
    from coachbot.errors import DomainError
    from coachbot.paths import domains_dir
    from coachbot.sim.tabletop.domain import parse_tabletop
    from coachbot.sim.tabletop.repair import prepare

    text = (domains_dir() / "tabletop" / "handoff.toml").read_text().replace('"laptop.n.01"', '"laptop.n.09"')
    with pytest.raises(DomainError, match="laptop.n.09") as err:
        prepare(parse_tabletop(text, "t.toml"))
    assert err.value.key == "vocabulary.values.laptop.similar"
    assert "laptop.n.09" in text.splitlines()[err.value.line - 1]


def word_vocab():
    """hand_vocab with words for the relations: "level" names upright, "apart" min_distance."""
    v = hand_vocab()
    fns = (Function("upright", ("objects",), E(("upright", "level"))),
           Function("min_distance", ("objects", "humans", "distance"), E(("apart", "close"))))
    return Vocabulary(fns, v.types, v.values)


def test_function_words_lift_a_leaf_above_its_parent():
    tree = build_tree(word_vocab())
    p = FeedbackProcessor(word_vocab(), LanguageSettings())
    level = score_tree(tree, p.process("keep the cup level"), 0.01)
    assert level["cup"] == 2.0 and level["upright(cup)"] == 3.0  # 1 + v_f 1 + 1/1
    assert ranked(["cup", "upright(cup)"], level) == ["upright(cup)", "cup"]
    # without the relation's word the scores are the thesis's: the leaf ties its parent, tree order decides
    plain = score_tree(tree, p.process("you spilled the cup"), 0.01)
    assert plain["cup"] == plain["upright(cup)"] == 2.0
    assert ranked(["cup", "upright(cup)"], plain) == ["cup", "upright(cup)"]


def test_function_words_alone_do_not_start_a_search():
    tree = build_tree(word_vocab())
    p = FeedbackProcessor(word_vocab(), LanguageSettings())
    ev = p.process("level please")
    assert ev.function_value("upright") == 1.0 and not ev.informative  # PARSEC is guessing: tree order
    s = score_tree(tree, ev, 0.01)
    assert s["upright(cup)"] == s["upright(table)"] == 0.0 and s["cup"] == 0.01


def test_a_word_that_names_a_parameter_is_not_also_a_function_word():
    p = FeedbackProcessor(word_vocab(), LanguageSettings())
    close = p.process("you came too close to me")
    assert close.value("type:distance") == 1.0 and close.function_value("min_distance") == 0.0
    apart = p.process("keep us apart, you came close")
    assert apart.functions["function:min_distance"] == Match(1.0, "apart", "exact")


def test_epsilon_goes_to_inner_nodes_and_a_single_value_inherits_its_type():
    tree = build_tree(hand_vocab())
    s = score_tree(tree, evidence({"type:humans": 1.0}), 0.01)
    # no evidence: the value "table" is near the top of the tree (epsilon), the leaf upright(table) is not
    assert s["table"] == 0.01 and s["upright(table)"] == 0.0
    # "a person" can only be the user: the user's node scores as if named
    assert s["type:humans"] == 2.0 and s["user"] == 2.0 and s["cup+user"] == 1.0
