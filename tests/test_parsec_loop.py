"""The PARSEC question generator (Algorithms 4 and 5) driven by the oracle, for every task and method."""

from types import SimpleNamespace as NS

import numpy as np
import pytest

from coachbot.parsec.evaluate import run_trials, summarize, trial_rng
from coachbot.parsec.loop import AskValue, Confirm, Explain, Note, Ranked, Run, parsec
from coachbot.parsec.oracle import drive
from coachbot.parsec.search import METHODS, NO, UNSURE, YES
from coachbot.paths import domains_dir
from coachbot.sim.tabletop.domain import load_tabletop
from coachbot.sim.tabletop.repair import prepare

SPECIFIC = {"handoff": "Keep the cup upright, you spilled my coffee.",
            "pouring": "Keep the cup above the bowl while you pour.",
            "cleaning": "Keep the cup at least 40 cm away from me."}


@pytest.fixture(scope="module")
def repairs():
    # Exact matches only, so the counts below do not depend on whether WordNet is installed.
    return {t: prepare(load_tabletop(domains_dir() / "tabletop" / f"{t}.toml"), use_wordnet=False)
            for t in ("handoff", "pouring", "cleaning", "handoff_limited")}


def transcript(repair, explanation, method, seed=0, reply=None, useless=False):
    """Run one trial; return the items yielded and the result (ties as the thesis shuffles them,
    or, with ``useless``, broken by what could change the plan)."""
    oracle = repair.oracle(explanation)
    items = []

    def answer(item):
        items.append(item)
        return reply(item, oracle) if reply else oracle.answer(item)

    setup = repair.setup()
    loop = parsec(setup.tree.shuffled(np.random.default_rng(seed)), setup.vocab, setup.check, setup.processor,
                  method=method, epsilon=setup.epsilon, max_rounds=setup.max_rounds,
                  useless=setup.useless if useless else None)
    return items, drive(loop, answer)


@pytest.mark.parametrize("task", ["handoff", "pouring", "cleaning"])
@pytest.mark.parametrize("method", METHODS)
def test_every_method_repairs_every_task(repairs, task, method):
    items, result = transcript(repairs[task], SPECIFIC[task], method)
    assert result.repaired and result.reason == "repaired" and result.rounds == 1
    assert [c.signature for c in result.constraints] == [repairs[task].domain.target.signature]
    assert isinstance(items[0], Run) and not items[0].outcome.success
    assert isinstance(items[1], Explain)
    asked = [i for i in items if isinstance(i, (Confirm, AskValue))]
    assert len(asked) == result.questions
    # bayes takes the 40 cm from the explanation instead of asking for it
    assert result.value_questions == (1 if task == "cleaning" and method != "bayes" else 0)
    final = [i for i in items if isinstance(i, Run)][-1]
    assert final.outcome.success
    # A question is never asked twice in a round.
    ids = [i.node.id for i in items if isinstance(i, Confirm)]
    assert len(ids) == len(set(ids))


@pytest.mark.parametrize("task", ["handoff", "pouring", "cleaning"])
def test_specific_explanations_need_few_questions_and_beat_the_tree(repairs, task):
    stats = {m: summarize(run_trials(repairs[task].setup(), repairs[task].oracle(SPECIFIC[task]), m, 30,
                                     trial_rng(0, 0))) for m in METHODS}
    assert stats["tree-nlp"]["mean_questions"] <= 4
    assert stats["tree-nlp"]["mean_questions"] < stats["tree"]["mean_questions"]
    assert all(s["repaired"] for s in stats.values())


def test_a_no_rules_out_everything_containing_it(repairs):
    items, _ = transcript(repairs["pouring"], "", "tree")
    type_of = {v.name: v.type for v in repairs["pouring"].domain.vocabulary.values}
    rejected, seen = [], []
    for i in items:
        if isinstance(i, Confirm):
            node = i.node
            for r in rejected:  # a rejected combination or type rules out what contains it
                assert not (r.kind == "params" and set(r.values) <= set(node.values)), (r.id, node.id)
                assert not (r.kind == "type" and (node.type == r.type or any(type_of[v] == r.type
                                                                             for v in node.values)))
            seen.append(node)
            if not node.is_leaf and not repairs["pouring"].oracle("").confirms(node):
                rejected.append(node)
    assert len(seen) == len({n.id for n in seen})


def test_nonsense_explanation_falls_back_to_tree_order(repairs):
    r = repairs["handoff"]
    for text in ("", "blorp zzz", "hmm"):
        items, res = transcript(r, text, "tree-nlp", seed=4)
        ranked = next(i for i in items if isinstance(i, Ranked))
        assert ranked.guessing
        tree_items, tree_res = transcript(r, text, "tree", seed=4)
        assert [i.node.id for i in items if isinstance(i, Confirm)] == \
               [i.node.id for i in tree_items if isinstance(i, Confirm)]
        assert res.questions == tree_res.questions


def test_unsure_is_not_a_no(repairs):
    r = repairs["handoff"]

    def unsure_at_first(item, oracle, state={"n": 0}):
        if isinstance(item, Confirm):
            state["n"] += 1
            if item.node.is_leaf and item.node.id == "upright(cup)" and not item.again:
                return UNSURE  # the right constraint, but the user is not sure yet
            if state["n"] == 1:
                return UNSURE  # an inner node: entered, not ruled out
        return oracle.answer(item)

    items, result = transcript(r, "it spilled", "tree-nlp", reply=unsure_at_first)
    assert result.repaired
    again = [i for i in items if isinstance(i, Confirm) and i.again]
    assert [i.node.id for i in again] == ["upright(cup)"]  # asked once more at the end, not dropped


def test_values_out_of_range_are_asked_again(repairs):
    answers = iter(["-5 cm", "3 km", UNSURE, "banana", "half a metre"])

    def reply(item, oracle):
        return next(answers) if isinstance(item, AskValue) else oracle.answer(item)

    items, result = transcript(repairs["cleaning"], SPECIFIC["cleaning"], "tree-nlp", reply=reply)
    problems = [i.problem for i in items if isinstance(i, AskValue)]
    assert problems == [None, "out_of_range", "out_of_range", "dont_know", "unparsed"]
    assert result.repaired and result.constraints[0].number(2) == 50.0
    assert result.value_questions == 5


def test_infeasible_value_is_asked_again_then_kept(repairs):
    answers = iter(["140 cm", "40 cm"])

    def reply(item, oracle):
        return next(answers) if isinstance(item, AskValue) else oracle.answer(item)

    items, result = transcript(repairs["cleaning"], SPECIFIC["cleaning"], "tree-nlp", reply=reply)
    assert any(isinstance(i, Note) and i.kind == "infeasible" for i in items)
    asks = [i for i in items if isinstance(i, AskValue)]
    assert asks[1].problem == "infeasible" and asks[1].parsed == 140.0
    assert result.repaired


def test_too_small_a_distance_keeps_the_loop_going(repairs):
    answers = iter(["10 cm", "40 cm"])

    def reply(item, oracle):
        return next(answers) if isinstance(item, AskValue) else oracle.answer(item)

    items, result = transcript(repairs["cleaning"], SPECIFIC["cleaning"], "tree-nlp", reply=reply)
    assert result.repaired and result.rounds == 2
    assert [c.describe() for c in result.constraints] == ["min_distance(cup, user, 40)"]  # the value was replaced
    assert sum(isinstance(i, Explain) for i in items) == 2


def test_a_vocabulary_that_cannot_express_the_repair_ends_the_loop(repairs):
    r = repairs["handoff_limited"]
    assert r.domain.target is None
    for method in METHODS:
        items, result = transcript(r, "you spilled it", method)
        assert result.reason == "exhausted" and not result.repaired and result.rounds == 1
        assert isinstance(items[-1], Note) and items[-1].kind == "exhausted"


def test_no_when_everything_is_refused_and_rounds_run_out():
    from coachbot.parsec.language import FeedbackProcessor, LanguageSettings
    from coachbot.parsec.tree import build_tree
    from coachbot.parsec.vocabulary import Entry, Function, ParamType, Value, Vocabulary

    v = Vocabulary((Function("upright", ("objects",)),), (ParamType("objects", "", Entry()),),
                   (Value("cup", "objects", "", Entry(("cup",))), Value("bowl", "objects", "", Entry(("bowl",)))))
    never = lambda cs: NS(planned=True, success=False)  # noqa: E731  (no constraint ever helps)
    loop = parsec(build_tree(v), v, never, FeedbackProcessor(v, LanguageSettings()), max_rounds=3)
    result = drive(loop, lambda item: "the cup" if isinstance(item, Explain) else YES if isinstance(item, Confirm)
                   else None)
    # Round 1 adds upright(cup); round 2 adds upright(bowl); round 3 has nothing new to offer.
    assert result.reason == "exhausted" and result.rounds == 3
    assert [c.signature for c in result.constraints] == ["upright(cup)", "upright(bowl)"]
    with pytest.raises(ValueError, match="unknown PARSEC method"):
        next(parsec(build_tree(v), v, never, FeedbackProcessor(v, LanguageSettings()), method="magic"))
    assert NO == "no"


def test_naming_the_relation_asks_the_constraint_first(repairs):
    # "level" names upright(...), "over" names above(...): the constraint itself is the first question
    for task, text, first in (("handoff", "Keep the mug level.", "upright(cup)"),
                              ("pouring", "Hold the mug over the bowl.", {"above(cup, receptacle)",
                                                                          "above(receptacle, cup)"})):
        items, result = transcript(repairs[task], text, "tree-nlp")
        asked = [i.node.id for i in items if isinstance(i, Confirm)]
        assert asked[0] in ({first} if isinstance(first, str) else first) and result.repaired
    # "over" with nothing named ("hand it over") is no evidence at all: PARSEC says it is guessing
    items, _ = transcript(repairs["handoff"], "That was not how to hand something over.", "tree-nlp")
    assert next(i for i in items if isinstance(i, Ranked)).guessing


def _two_cups():
    from coachbot.parsec.language import FeedbackProcessor, LanguageSettings
    from coachbot.parsec.tree import build_tree
    from coachbot.parsec.vocabulary import Entry, Function, ParamType, Value, Vocabulary

    v = Vocabulary((Function("upright", ("objects",)),), (ParamType("objects", "", Entry()),),
                   (Value("bowl", "objects", "", Entry(("bowl",))), Value("cup", "objects", "", Entry(("cup",)))))
    return v, build_tree(v), FeedbackProcessor(v, LanguageSettings())


def test_plan_ties_ask_first_what_could_change_the_motion():
    from coachbot.parsec.evaluate import Setup
    from coachbot.parsec.oracle import Oracle
    from coachbot.parsec.vocabulary import Constraint

    v, tree, processor = _two_cups()
    check = lambda cs: NS(planned=True, success=any(c.signature == "upright(cup)" for c in cs))  # noqa: E731
    seen = []

    def useless(constraints, candidates):
        seen.append((constraints, {c.signature for c in candidates}))
        return frozenset({"upright(bowl)"})  # the robot does not hold the bowl

    oracle = Oracle(Constraint("upright", ("cup",)), {"cup": "objects", "bowl": "objects"}, "the cup and the bowl")
    for method in ("tree-nlp", "nlp"):
        plan = summarize(run_trials(Setup(tree, v, check, processor, useless=useless), oracle, method, 20,
                                    trial_rng(0, 0)))
        shuffle = summarize(run_trials(Setup(tree, v, check, processor), oracle, method, 20, trial_rng(0, 0)))
        assert plan["max"] == 1 and plan["repaired"]  # the tie goes to the cup in every shuffle
        assert shuffle["max"] == 2 and shuffle["mean_questions"] > 1  # the thesis's shuffle: sometimes the bowl
    assert seen[0] == ((), {"upright(bowl)", "upright(cup)"})
    # the tree method does not rank, so it has no ties to break (and does not ask the planner)
    seen.clear()
    loop = parsec(tree, v, check, processor, method="tree", useless=useless)
    items = []
    drive(loop, lambda item: items.append(item) or oracle.answer(item))
    assert next(i for i in items if isinstance(i, Ranked)).useful is None and not seen


def test_ties_are_ranked_again_after_each_answer(repairs):
    # "tilting" names an angle: max_tilt(cup, angle) comes first. Once it is refused, the angle type
    # (score 2) can no longer lead to a constraint that changes the motion, so the cup (also 2) comes
    # before it in every shuffle.
    for seed in range(10):
        items, result = transcript(repairs["handoff"], "Keep the cup from tilting when you bring it over.",
                                   "tree-nlp", seed=seed, useless=True)
        assert [i.node.id for i in items if isinstance(i, Confirm)] == ["max_tilt(cup, angle)", "cup", "upright(cup)"]
        assert result.repaired


def test_a_confirmed_constraint_with_no_motion_is_left_out(repairs):
    from coachbot.parsec.oracle import Oracle
    from coachbot.parsec.vocabulary import Constraint

    r = repairs["pouring"]
    type_of = {v.name: v.type for v in r.domain.vocabulary.values}
    wrong = Oracle(Constraint("above", ("receptacle", "cup")), type_of, "hold the bowl over the cup")
    items = []
    setup = r.setup()
    result = drive(parsec(setup.tree, setup.vocab, setup.check, setup.processor, max_rounds=2),
                   lambda item: items.append(item) or wrong.answer(item))
    notes = [i for i in items if isinstance(i, Note) and i.kind == "infeasible"]
    assert len(notes) == 2 and notes[0].data["constraint"].signature == "above(receptacle, cup)"
    assert result.constraints == () and result.reason == "rounds" and not result.repaired


def test_a_guess_breaks_no_ties(repairs):
    # nothing matched: tree order, as the issue asks; the planner's list is not used (nor logged as used)
    items, _ = transcript(repairs["handoff"], "blorp zzz", "tree-nlp", seed=3, useless=True)
    plain, _ = transcript(repairs["handoff"], "blorp zzz", "tree", seed=3)
    ranked = next(i for i in items if isinstance(i, Ranked))
    assert ranked.guessing and ranked.useful is None
    assert [i.node.id for i in items if isinstance(i, Confirm)] == [i.node.id for i in plain if isinstance(i, Confirm)]


def test_the_oracle_withdraws_a_value_question_for_another_constraint(repairs):
    from coachbot.parsec.vocabulary import Constraint

    o = repairs["cleaning"].oracle()
    target, other = Constraint("min_distance", ("cup", "user", "distance")), Constraint(
        "min_distance", ("laptop", "user", "distance"))
    ptype = repairs["cleaning"].domain.vocabulary.type("distance")
    assert o.answer(AskValue(target, 2, ptype)) == o.values[2]  # its own number, as text ("40 cm")
    assert o.answer(AskValue(other, 2, ptype)) == NO
