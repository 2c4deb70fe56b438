"""The bayes method: prior, posterior updates, question choice, "not sure", several missing
constraints, the entropy bound, the CLI; and that the thesis's three methods give the numbers they gave before."""

from types import SimpleNamespace as NS

import numpy as np
import pytest

from coachbot.parsec.bayes import BayesSearch, binary_entropy
from coachbot.parsec.evaluate import run_trials, summarize, trial_rng
from coachbot.parsec.language import FeedbackProcessor, LanguageSettings
from coachbot.parsec.loop import AskValue, Confirm, Note, Ranked, parsec
from coachbot.parsec.oracle import Oracle, drive
from coachbot.parsec.prior import BASE_WEIGHT, TEMPERATURE, Example, entropy_bits, fit_prior, softmax_prior, tree_prior
from coachbot.parsec.search import METHODS, NO, THESIS_METHODS, UNSURE, YES
from coachbot.parsec.tree import build_tree
from coachbot.parsec.vocabulary import Constraint, Entry, Function, ParamType, Value, Vocabulary
from coachbot.paths import domains_dir
from coachbot.sim.tabletop.domain import load_tabletop
from coachbot.sim.tabletop.repair import prepare


def _vocab():
    """Two objects, one person, a distance: upright(o), above(o, o), min_distance(o, person, distance)."""
    return Vocabulary(
        (Function("upright", ("objects",), Entry(("upright", "level"))), Function("above", ("objects", "objects")),
         Function("min_distance", ("objects", "humans", "distance"))),
        (ParamType("objects", "an object", Entry(("thing",))), ParamType("humans", "a person", Entry(("person",))),
         ParamType("distance", "a distance", Entry(("far", "close")), lifted=True, unit="cm", minimum=1, maximum=150)),
        (Value("cup", "objects", "the cup", Entry(("cup", "mug"))), Value("bowl", "objects", "the bowl", Entry(("bowl",))),
         Value("user", "humans", "you", Entry(("me",))), Value("distance", "distance", "a distance", Entry(), lifted=True)))


@pytest.fixture(scope="module")
def toy():
    v = _vocab()
    return v, build_tree(v)


def _uniform(tree):
    leaves = tree.leaves()
    return {leaf: 1 / len(leaves) for leaf in leaves}


def _walk(search, target, type_of, reply=None):
    """Run a BayesSearch against a truthful oracle for ``target``; return (asked node ids, result)."""
    oracle = Oracle(target, type_of, "")
    walk, asked, answer = search.run(), [], None
    try:
        while True:
            q = walk.send(answer)
            asked.append(q.node.id)
            answer = reply(q, oracle) if reply else oracle.answer(q)
    except StopIteration as stop:
        return asked, stop.value


# ---------------------------------------------------------------------------------- the prior
def test_the_prior_is_a_softmax_of_the_scores_on_a_base():
    p = softmax_prior({"a": 1.0, "b": 0.0}, temperature=0.5)
    assert p["a"] / p["b"] == pytest.approx(np.exp(2.0))
    assert sum(softmax_prior({"a": 0.0, "b": 0.0, "c": 5.0}, 1.0, skip=("c",)).values()) == pytest.approx(1.0)
    based = softmax_prior({"a": 0.0, "b": 0.0}, 1.0, base={"a": 0.8, "b": 0.2}, base_weight=1.0)
    assert based["a"] == pytest.approx(0.8)
    assert softmax_prior({"a": 0.0, "b": 0.0}, 1.0, base={"a": 0.8, "b": 0.2}, base_weight=0.0)["a"] == pytest.approx(0.5)
    with pytest.raises(ValueError, match="positive"):
        softmax_prior({"a": 1.0}, 0.0)
    with pytest.raises(ValueError, match="no constraint"):
        softmax_prior({"a": 1.0}, 1.0, skip=("a",))


def test_entropy_and_the_temperature_fit():
    assert entropy_bits({"a": 0.25, "b": 0.25, "c": 0.25, "d": 0.25}) == pytest.approx(2.0)
    assert entropy_bits({"a": 1.0}) == 0.0
    assert binary_entropy(0.5) == pytest.approx(1.0) and binary_entropy(0.0) == 0.0
    # the target is always the best-scored leaf: the sharpest temperature wins; never: the flattest
    right = [Example({"a": 1.0, "b": 0.0}, "a")] * 3
    assert fit_prior(right, (0.1, 1.0, 10.0), (0.0,)) == (0.1, 0.0)
    assert fit_prior([Example({"a": 1.0, "b": 0.0}, "b")], (0.1, 1.0, 10.0), (0.0,)) == (10.0, 0.0)
    # the base weight: a base that favours the target is used; ruled out leaves do not count
    based = [Example({"a": 0.0, "b": 0.0, "c": 0.0}, "a", {"a": 0.8, "b": 0.1, "c": 0.1})]
    assert fit_prior(based, (1.0,), (0.0, 1.0)) == (1.0, 1.0)
    ruled = [Example({"a": 0.0, "b": 1.0, "c": 0.0}, "a", possible=frozenset({"a", "c"}))] * 2
    assert fit_prior(ruled, (0.1, 1.0), (0.0,)) == (1.0, 0.0)  # b's score is no evidence against a: a tie, the flatter
    with pytest.raises(ValueError, match="no examples"):
        fit_prior([])


def test_the_tree_prior_follows_the_walk_from_the_root(toy):
    _, tree = toy
    p = tree_prior(tree)
    assert sum(p.values()) == pytest.approx(1.0) and set(p) == set(tree.leaves())
    # a person and a distance are types with one value each: their constraints collect the most mass
    assert max(p, key=p.__getitem__).startswith("min_distance")
    assert p["upright(cup)"] == pytest.approx(p["upright(bowl)"])


# ---------------------------------------------------------------------------------- posterior updates
def test_a_no_removes_the_subtree_and_a_yes_keeps_only_it(toy):
    _, tree = toy
    s = BayesSearch(tree, _uniform(tree))
    s.update("cup", NO)
    assert all("cup" not in leaf for leaf in s.posterior())
    assert sum(s.posterior().values()) == pytest.approx(1.0)
    s = BayesSearch(tree, _uniform(tree))
    s.update("type:humans", YES)
    assert set(s.posterior()) == set(tree.below["type:humans"])
    assert s.posterior() == pytest.approx({k: 1 / len(tree.below["type:humans"]) for k in tree.below["type:humans"]})


def test_not_sure_changes_nothing_and_is_not_asked_again(toy):
    v, tree = toy
    s = BayesSearch(tree, _uniform(tree))
    first = s.choose()
    before = s.posterior()
    s.update(first, UNSURE)
    assert s.posterior() == before and s.choose() != first
    with pytest.raises(ValueError, match="yes, no or unsure"):
        s.update(first, "maybe")


def test_a_constraint_answered_not_sure_is_asked_again_at_the_end(toy):
    v, tree = toy
    type_of = {x.name: x.type for x in v.values}
    target = Constraint("upright", ("cup",))
    prior = {k: (0.9 if k == "upright(cup)" else 0.1 / 7) for k in tree.leaves()}
    unsure_once: set[str] = set()

    def reply(q, oracle):
        if q.node.id == "upright(cup)" and not q.again:
            unsure_once.add(q.node.id)
            return UNSURE
        return oracle.answer(q)

    asked, found = _walk(BayesSearch(tree, prior), target, type_of, reply)
    assert asked[0] == "upright(cup)" and asked[-1] == "upright(cup)" and found == target


# ---------------------------------------------------------------------------------- the question
def test_a_likely_constraint_is_asked_at_once_and_a_flat_prior_is_split(toy):
    _, tree = toy
    prior = {k: (0.8 if k == "above(cup, bowl)" else 0.2 / 7) for k in tree.leaves()}
    assert BayesSearch(tree, prior).choose() == "above(cup, bowl)"
    s = BayesSearch(tree, _uniform(tree))
    q, n = s.choose(), len(tree.leaves())
    assert q is not None and not tree.nodes[q].is_leaf  # a lone constraint is 1 in 6: an inner node splits better
    # no question splits the equally likely constraints closer to half
    best = min(abs(len(tree.below[x]) / n - 0.5) for x in tree.bfs() if 0 < len(tree.below[x]) < n)
    assert abs(len(tree.below[q]) / n - 0.5) == pytest.approx(best)


def test_a_question_whose_answer_is_certain_is_never_asked(toy):
    _, tree = toy
    s = BayesSearch(tree, _uniform(tree))
    s.update("type:humans", YES)  # only min_distance(cup|bowl, user, distance) left: "a person?" is no question now
    cands = s.candidates()
    assert all(0 < len(ys) < len(s.alive) or len(ys) == 1 for ys in cands)
    assert "user" not in cands.values() and "type:distance" not in cands.values()


def test_equal_questions_go_to_what_could_change_the_plan(toy):
    _, tree = toy
    prior = {k: (0.4 if k.startswith("min_distance") else 0.2 / 6) for k in tree.leaves()}
    for useful in ("min_distance(cup, user, distance)", "min_distance(bowl, user, distance)"):
        assert BayesSearch(tree, prior, useful=frozenset({useful})).choose() == useful


def test_the_search_finds_every_constraint_and_stops_on_an_unknown_one(toy):
    v, tree = toy
    type_of = {x.name: x.type for x in v.values}
    for leaf in tree.leaves():
        asked, found = _walk(BayesSearch(tree, _uniform(tree)), tree.nodes[leaf].constraint, type_of)
        assert found == tree.nodes[leaf].constraint and len(asked) == len(set(asked))
    asked, found = _walk(BayesSearch(tree, _uniform(tree)), Constraint("below", ("cup", "bowl")), type_of)
    assert found is None and len(asked) <= len(tree.nodes)


def test_the_mean_over_targets_drawn_from_the_prior_is_at_least_the_entropy(toy):
    v, tree = toy
    type_of = {x.name: x.type for x in v.values}
    for prior in (_uniform(tree), {k: (0.65 if k == "upright(cup)" else 0.05) for k in tree.leaves()}, tree_prior(tree)):
        mean = sum(p * len(_walk(BayesSearch(tree, prior), tree.nodes[k].constraint, type_of)[0])
                   for k, p in prior.items())
        assert mean >= entropy_bits(prior) - 1e-9


# ---------------------------------------------------------------------------------- in the loop
def _check_needing(*targets):
    need = {t.signature for t in targets}
    return lambda cs: NS(planned=True, success=need <= {c.signature for c in cs})


def test_bayes_rules_out_what_cannot_change_the_plan_in_both_tie_modes_and_the_thesis_methods_do_not(toy):
    """The planner's test (``useless``): bayes gives no prior mass to a constraint that cannot change
    the failing plan, in both tie modes; Tree-NLP uses it only to break ties, so with the thesis's
    shuffled ties it asks exactly what it asks without the test."""
    v, tree = toy
    proc = FeedbackProcessor(v, LanguageSettings())
    target = Constraint("above", ("cup", "bowl"))
    type_of = {x.name: x.type for x in v.values}
    oracle = Oracle(target, type_of, "the cup")  # words that point at every constraint on the cup

    def only_the_target_matters(constraints, candidates):
        return frozenset(c.signature for c in candidates if c.signature != target.signature)

    def run(method, useless, plan_ties):
        loop = parsec(tree, v, _check_needing(target), proc, method=method, useless=useless, plan_ties=plan_ties)
        return drive(loop, oracle.answer)

    for plan_ties in (True, False):
        ruled = run("bayes", only_the_target_matters, plan_ties)
        assert ruled.repaired and ruled.questions == 1 and ruled.entropy == 0  # nothing else is possible
        free = run("bayes", None, plan_ties)
        assert free.repaired and free.questions > 1
    plain = run("tree-nlp", None, True)
    assert run("tree-nlp", only_the_target_matters, False).questions == plain.questions


def test_bayes_rules_out_while_guessing_and_counts_a_relation_word_alone(toy):
    """With no words that name a thing, the thesis's rankings guess in tree order; bayes still
    rules out what cannot change the plan, and a relation's word alone ("keep it level") is
    evidence for its constraints in bayes's prior, not in Tree-NLP's ranking."""
    v, tree = toy
    proc = FeedbackProcessor(v, LanguageSettings())
    target = Constraint("upright", ("cup",))
    type_of = {x.name: x.type for x in v.values}

    def run(method, said, useless=None):
        items: list = []
        oracle = Oracle(target, type_of, said)
        result = drive(parsec(tree, v, _check_needing(target), proc, method=method, useless=useless),
                       lambda item: (items.append(item), oracle.answer(item))[1])
        return result, next(i for i in items if isinstance(i, Ranked))

    def all_but_the_cup(constraints, candidates):
        return frozenset(c.signature for c in candidates if "cup" not in c.args)

    ruled, ranked = run("bayes", "blorp", all_but_the_cup)
    assert ranked.guessing and ruled.repaired
    free, _ = run("bayes", "blorp")
    assert ruled.questions < free.questions
    assert run("tree-nlp", "blorp", all_but_the_cup)[0].questions == run("tree-nlp", "blorp")[0].questions
    level, ranked = run("bayes", "keep it level")
    assert not ranked.guessing and ranked.scores["upright(cup)"] > 0 and ranked.scores["above(cup, bowl)"] == 0
    assert level.questions < free.questions
    assert run("tree-nlp", "keep it level")[1].guessing


def test_several_missing_constraints_take_one_round_each_and_keep_the_noes(toy):
    v, tree = toy
    type_of = {x.name: x.type for x in v.values}
    a, b = Constraint("upright", ("cup",)), Constraint("above", ("cup", "bowl"))
    missing = {a.signature: a, b.signature: b}
    asked: list[list[str]] = [[]]

    def reply(item):  # a truthful user with two missing constraints, who knows what was added
        if isinstance(item, Ranked):
            asked.append([])
        if isinstance(item, Note) and item.kind == "added":
            missing.pop(item.data["constraint"].signature)
        if isinstance(item, Confirm):
            asked[-1].append(item.node.id)
            return YES if any(Oracle(c, type_of, "").confirms(item.node) for c in missing.values()) else NO
        return "keep the cup level" if not isinstance(item, AskValue) else None

    result = drive(parsec(tree, v, _check_needing(a, b), FeedbackProcessor(v, LanguageSettings()), method="bayes"),
                   reply)
    assert result.repaired and result.rounds == 2 and {c.signature for c in result.constraints} == {a.signature, b.signature}
    first, second = asked[1], asked[2]
    assert first[-1] == "upright(cup)" and second[-1] == "above(cup, bowl)"
    # what the first round ruled out is not asked again
    no_in_first = [n for n in first if not any(Oracle(c, type_of, "").confirms(tree.nodes[n]) for c in (a, b))]
    assert not set(no_in_first) & set(second)


def test_a_number_in_the_explanation_is_not_asked(toy):
    v, tree = toy
    target = Constraint("min_distance", ("cup", "user", "distance"))
    type_of = {x.name: x.type for x in v.values}
    proc = FeedbackProcessor(v, LanguageSettings())
    for method, said, values in (("bayes", "keep the cup 40 cm from me", 0), ("tree-nlp", "keep the cup 40 cm from me", 1),
                                 ("bayes", "keep the cup far from me", 1)):
        oracle = Oracle(target, type_of, said, values={2: "40 cm"})
        items: list = []
        result = drive(parsec(tree, v, _check_needing(target), proc, method=method),
                       lambda item, o=oracle: (items.append(item), o.answer(item))[1])
        assert result.repaired and result.value_questions == values, (method, said)
        assert result.constraints[0].number(2) == 40.0
        assert any(isinstance(i, Note) and i.kind == "stated" for i in items) == (values == 0)


def test_the_loop_reports_the_prior_entropy_only_for_bayes(toy):
    v, tree = toy
    proc = FeedbackProcessor(v, LanguageSettings())
    target = Constraint("upright", ("cup",))
    type_of = {x.name: x.type for x in v.values}
    for method in METHODS:
        r = drive(parsec(tree, v, _check_needing(target), proc, method=method), Oracle(target, type_of, "the mug").answer)
        assert r.repaired and ((r.entropy is not None) == (method == "bayes"))
        if r.entropy is not None:
            assert 0 < r.entropy < np.log2(len(tree.leaves()))
    assert METHODS[0] == "bayes" and set(METHODS) == {"bayes", *THESIS_METHODS}


# ---------------------------------------------------------------------------------- the real tasks
@pytest.fixture(scope="module")
def repairs():
    # exact matches only, so the numbers do not depend on whether WordNet is installed
    return {t: prepare(load_tabletop(domains_dir() / "tabletop" / f"{t}.toml"), use_wordnet=False)
            for t in ("handoff", "pouring", "cleaning")}


#: Mean questions of the thesis's three methods (20 trials, rows 0..2, exact matches only) from the code
#: before the bayes method was added (commit 1b3eabd, on today's domain files): they must not move.
BEFORE = {
    'handoff|You spilled it, keep the mug level.|tree-nlp|plan': 1.0,
    'handoff|You spilled it, keep the mug level.|tree-nlp|shuffle': 1.0,
    'handoff|You spilled it, keep the mug level.|tree|plan': 6.85,
    'handoff|You spilled it, keep the mug level.|tree|shuffle': 6.85,
    'handoff|You spilled it, keep the mug level.|nlp|plan': 1.0,
    'handoff|You spilled it, keep the mug level.|nlp|shuffle': 1.0,
    'handoff|It went everywhere.|tree-nlp|plan': 6.25,
    'handoff|It went everywhere.|tree-nlp|shuffle': 6.25,
    'handoff|It went everywhere.|tree|plan': 6.25,
    'handoff|It went everywhere.|tree|shuffle': 6.25,
    'handoff|It went everywhere.|nlp|plan': 23.25,
    'handoff|It went everywhere.|nlp|shuffle': 23.25,
    'handoff|Keep the cup from tilting when you bring it over.|tree-nlp|plan': 3.0,
    'handoff|Keep the cup from tilting when you bring it over.|tree-nlp|shuffle': 4.0,
    'handoff|Keep the cup from tilting when you bring it over.|tree|plan': 6.95,
    'handoff|Keep the cup from tilting when you bring it over.|tree|shuffle': 6.95,
    'handoff|Keep the cup from tilting when you bring it over.|nlp|plan': 2.0,
    'handoff|Keep the cup from tilting when you bring it over.|nlp|shuffle': 7.1,
    'pouring|You missed the bowl, it has moved to the right.|tree-nlp|plan': 4.5,
    'pouring|You missed the bowl, it has moved to the right.|tree-nlp|shuffle': 7.8,
    'pouring|You missed the bowl, it has moved to the right.|tree|plan': 8.95,
    'pouring|You missed the bowl, it has moved to the right.|tree|shuffle': 8.95,
    'pouring|You missed the bowl, it has moved to the right.|nlp|plan': 2.5,
    'pouring|You missed the bowl, it has moved to the right.|nlp|shuffle': 9.9,
    'pouring|Wrong spot.|tree-nlp|plan': 9.25,
    'pouring|Wrong spot.|tree-nlp|shuffle': 9.25,
    'pouring|Wrong spot.|tree|plan': 9.25,
    'pouring|Wrong spot.|tree|shuffle': 9.25,
    'pouring|Wrong spot.|nlp|plan': 18.35,
    'pouring|Wrong spot.|nlp|shuffle': 18.35,
    'cleaning|You came too close to me, stay further away.|tree-nlp|plan': 3.0,
    'cleaning|You came too close to me, stay further away.|tree-nlp|shuffle': 4.9,
    'cleaning|You came too close to me, stay further away.|tree|plan': 6.0,
    'cleaning|You came too close to me, stay further away.|tree|shuffle': 6.0,
    'cleaning|You came too close to me, stay further away.|nlp|plan': 2.0,
    'cleaning|You came too close to me, stay further away.|nlp|shuffle': 3.8,
    'cleaning|Keep the cup at least 40 cm away from me.|tree-nlp|plan': 2.0,
    'cleaning|Keep the cup at least 40 cm away from me.|tree-nlp|shuffle': 2.0,
    'cleaning|Keep the cup at least 40 cm away from me.|tree|plan': 6.7,
    'cleaning|Keep the cup at least 40 cm away from me.|tree|shuffle': 6.7,
    'cleaning|Keep the cup at least 40 cm away from me.|nlp|plan': 2.0,
    'cleaning|Keep the cup at least 40 cm away from me.|nlp|shuffle': 2.0,
    'cleaning|Careful.|tree-nlp|plan': 6.5,
    'cleaning|Careful.|tree-nlp|shuffle': 6.5,
    'cleaning|Careful.|tree|plan': 6.5,
    'cleaning|Careful.|tree|shuffle': 6.5,
    'cleaning|Careful.|nlp|plan': 13.45,
    'cleaning|Careful.|nlp|shuffle': 13.45,
}


def test_the_thesis_methods_give_the_numbers_they_gave_before(repairs):
    for key, want in BEFORE.items():
        task, text, method, ties = key.split("|")
        row = {"handoff": ["You spilled it, keep the mug level.", "It went everywhere.",
                           "Keep the cup from tilting when you bring it over."],
               "pouring": ["You missed the bowl, it has moved to the right.", "Wrong spot."],
               "cleaning": ["You came too close to me, stay further away.", "Keep the cup at least 40 cm away from me.",
                            "Careful."]}[task].index(text)
        r = repairs[task]
        got = summarize(run_trials(r.setup(ties == "plan"), r.oracle(text), method, 20, trial_rng(0, row)))
        assert got["mean_questions"] == want, key


@pytest.mark.parametrize("ties", ["plan", "shuffle"])
def test_bayes_needs_fewer_questions_than_tree_nlp_and_tree_here(repairs, ties):
    texts = {"handoff": "You spilled it, keep the mug level.", "pouring": "You missed the bowl, it has moved to the right.",
             "cleaning": "Careful."}
    for task, text in texts.items():
        r = repairs[task]
        got = {m: summarize(run_trials(r.setup(ties == "plan"), r.oracle(text), m, 20, trial_rng(0, 0)))
               for m in METHODS}
        assert all(g["repaired"] for g in got.values())
        # (NLP can win one explanation: with plan ties it asks the one useful leaf among 14 tied ones)
        assert got["bayes"]["mean_questions"] <= min(got[m]["mean_questions"] for m in ("tree-nlp", "tree")), (task, got)
        h = got["bayes"]["entropy_bits"]
        assert h >= 0 and (got["bayes"]["ratio"] is None if h == 0 else got["bayes"]["ratio"] > 0)


def test_the_shipped_prior_is_the_fit_on_the_tuning_explanations(tmp_path, capsys):
    """TEMPERATURE and BASE_WEIGHT are what ``eval parsec --calibrate`` fits on the tuning file (with
    WordNet, as shipped), and the command says so in one line, or in JSON."""
    from coachbot.evaluate.parsec_commands import calibrate_file, eval_command
    from coachbot.wordnet_setup import find_wordnet

    if not find_wordnet().ok:
        pytest.skip("the shipped prior was fitted with WordNet")
    fit = calibrate_file(domains_dir() / "tabletop" / "explanations.tsv")
    assert (fit["temperature"], fit["base_weight"]) == (TEMPERATURE, BASE_WEIGHT)
    assert fit["explanations"] == 54 and fit["log_likelihood"] == fit["shipped"]["log_likelihood"]
    small = tmp_path / "few.tsv"
    small.write_text("handoff\tkeep the cup level\thigh\npouring\tpour over the bowl\thigh\n")
    assert eval_command(NS(explanations=str(small), calibrate=True, json=False)) == 0
    out = capsys.readouterr().out
    assert out.count("\n") == 1 and "2 explanations" in out and "temperature" in out


def test_the_commands_and_the_scenario_know_every_method():
    from coachbot.evaluate.parsec_commands import METHODS as COMMAND_METHODS
    from coachbot.registry import SCENARIOS

    assert COMMAND_METHODS == METHODS
    assert SCENARIOS["tabletop"].conditions == METHODS  # the TUI's default (the first) is bayes


def test_calibrating_on_a_task_whose_target_cannot_be_said_is_a_one_line_error(tmp_path):
    from coachbot.errors import DomainError
    from coachbot.evaluate.parsec_commands import calibrate_file

    bad = tmp_path / "limited.tsv"
    bad.write_text("handoff\tkeep the cup level\thigh\nhandoff_limited\tkeep the cup level\thigh\n")
    with pytest.raises(DomainError, match=r"limited.tsv:2: .*cannot express its target upright\(cup\)"):
        calibrate_file(bad)
