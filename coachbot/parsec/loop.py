"""Algorithm 4 (PARSEC) as a pure generator of questions, driven alike by the TUI, transcripts and
the evaluation.

The generator yields what the robot does or asks, and is sent the user's answers::

    Run       the skill was planned and executed (send None)
    Explain   "What went wrong?" (send the explanation text)
    Ranked    the explanation was scored; ``guessing`` when nothing matched (send None)
    Confirm   a yes/no question about a tree node (send YES, NO or UNSURE)
    AskValue  the number for a lifted parameter (send the text typed, e.g. "about 30 cm", UNSURE, or
              NO to withdraw the confirmation: the constraint is dropped and the next round begins)
    Note      something worth saying: added, infeasible, withdrawn, exhausted, gave_up, stated (the
              ``bayes`` method took a lifted number from the explanation) (send None)

and returns a :class:`ParsecResult`. One constraint is added per round, then the skill is planned
again (``check``); the loop ends when the plan succeeds, when a round confirms nothing (the
vocabulary cannot express the repair: ``exhausted``), or after ``max_rounds`` rounds. A confirmed
constraint that makes planning impossible is not kept; for a lifted one the value is asked again.

Example (one function, two objects; the check succeeds once any constraint is added)::

    >>> from coachbot.parsec.vocabulary import Entry, Function, ParamType, Value, Vocabulary
    >>> from coachbot.parsec.tree import build_tree
    >>> from coachbot.parsec.language import FeedbackProcessor, LanguageSettings
    >>> from types import SimpleNamespace as NS
    >>> v = Vocabulary((Function("upright", ("objects",)),), (ParamType("objects", "an object", Entry()),),
    ...                (Value("cup", "objects", "the cup", Entry(("cup",))), Value("bowl", "objects", "", Entry())))
    >>> check = lambda cs: NS(planned=True, success=bool(cs))
    >>> g = parsec(build_tree(v), v, check, FeedbackProcessor(v, LanguageSettings()), method="tree-nlp")
    >>> [type(g.send(None)).__name__, type(g.send(None)).__name__]  # the failed run, then "what went wrong?"
    ['Run', 'Explain']
    >>> type(g.send("keep the cup straight")).__name__
    'Ranked'
    >>> g.send(None).node.id   # the best node, "the cup", has one constraint below it: asked as that
    'upright(cup)'
    >>> [type(g.send(YES)).__name__, type(g.send(None)).__name__]
    ['Note', 'Run']
    >>> try:
    ...     g.send(None)
    ... except StopIteration as stop:
    ...     print(stop.value.reason, stop.value.questions)
    repaired 1
"""

from __future__ import annotations

from collections.abc import Callable, Generator
from dataclasses import dataclass, field
from typing import Any, Protocol, cast

from coachbot.parsec.bayes import BayesSearch
from coachbot.parsec.language import Evidence, FeedbackProcessor
from coachbot.parsec.prior import BASE_WEIGHT, TEMPERATURE, bayes_prior, entropy_bits, tree_prior
from coachbot.parsec.scoring import score_tree
from coachbot.parsec.search import METHODS, NO, UNSURE, YES, Confirm, Search
from coachbot.parsec.tree import ParsecTree
from coachbot.parsec.units import ground, stated_quantity
from coachbot.parsec.vocabulary import Constraint, ParamType, Vocabulary

__all__ = ["METHODS", "YES", "NO", "UNSURE", "Run", "Explain", "Ranked", "Confirm", "AskValue", "Note",
           "ParsecResult", "parsec"]


class CheckResult(Protocol):
    """What ``check`` returns: whether a plan exists, and whether executing it succeeded."""

    planned: bool
    success: bool


#: The planner's test: given the constraints so far and candidates, the signatures of those that
#: cannot change the plan.
Useless = Callable[[tuple[Constraint, ...], tuple[Constraint, ...]], frozenset[str]]


@dataclass(frozen=True)
class Run:
    round: int
    constraints: tuple[Constraint, ...]
    outcome: Any


@dataclass(frozen=True)
class Explain:
    round: int


@dataclass(frozen=True)
class Ranked:
    """The explanation's evidence, every node's score, and the best (``top``: (node id, score), best first).

    Attributes:
        useful: The constraints that could change the plan, which win ties (None when nothing is
            ranked, or ties are left shuffled).
        entropy: The ``bayes`` method's prior entropy in bits (None for the other methods).
    """

    round: int
    evidence: Evidence
    guessing: bool
    uses_explanation: bool
    top: tuple[tuple[str, float], ...]
    scores: dict[str, float] = field(default_factory=dict)
    useful: frozenset[str] | None = None
    entropy: float | None = None


@dataclass(frozen=True)
class AskValue:
    """Ask for the number of lifted argument ``position`` of ``constraint``.

    Attributes:
        problem: Why it is asked again: ``unparsed``, ``out_of_range``, ``dont_know`` or
            ``infeasible`` (None the first time).
        parsed: The rejected number, for ``out_of_range`` and ``infeasible``.
        said: The rejected answer as typed.
    """

    constraint: Constraint
    position: int
    type: ParamType
    problem: str | None = None
    parsed: float | None = None
    said: str | None = None


@dataclass(frozen=True)
class Note:
    kind: str
    data: dict = field(default_factory=dict)


@dataclass(frozen=True)
class ParsecResult:
    """How the loop ended.

    Attributes:
        reason: ``already_fine``, ``repaired``, ``exhausted`` (nothing confirmed in a round) or
            ``rounds`` (``max_rounds`` rounds without success).
        questions: Yes/no questions plus value questions asked.
        value_questions: Of those, the value questions.
        entropy: The ``bayes`` method's prior entropy (bits) in the first round (None otherwise).
    """

    constraints: tuple[Constraint, ...]
    repaired: bool
    reason: str
    questions: int
    value_questions: int
    rounds: int
    entropy: float | None = None


def parsec(tree: ParsecTree, vocab: Vocabulary, check: Callable[[tuple[Constraint, ...]], CheckResult],
           processor: FeedbackProcessor, *, method: str = "tree-nlp", epsilon: float = 0.01,
           known: tuple[Constraint, ...] = (), max_rounds: int = 4, value_tries: int = 3,
           useless: Useless | None = None,
           plan_ties: bool = True,
           temperature: float = TEMPERATURE, base_weight: float = BASE_WEIGHT) -> Generator[Any, Any, ParsecResult]:
    """Algorithm 4. See the module docstring for what is yielded and sent.

    Args:
        tree: The PARSEC tree (already shuffled, for trials).
        vocab: The vocabulary the tree was built from.
        check: Plans and executes the skill under the given constraints.
        processor: Feedback processing for explanations.
        method: ``bayes``, ``tree-nlp``, ``tree`` or ``nlp``.
        epsilon: The epsilon of the scoring rule.
        known: Known constraints K.
        max_rounds: Rounds (explanations) before giving up.
        value_tries: How often a lifted value that makes planning impossible is asked again.
        useless: Given the constraints so far and candidate constraints, the signatures of those
            that cannot change the plan. With ``plan_ties`` the ranking methods break ties in favour
            of the others (see :mod:`coachbot.parsec.search`); without, the thesis's shuffled ties
            decide. ``bayes`` also rules them out of its prior in both tie modes: a constraint the
            failing plan already keeps, or that no plan can keep, cannot be the one that repairs it.
        plan_ties: Whether ``useless`` breaks ties (False: the thesis's shuffle).
        temperature: The ``bayes`` prior's softmax temperature (:mod:`coachbot.parsec.prior`).
    """
    if method not in METHODS:
        raise ValueError(f"unknown PARSEC method {method!r}; expected one of {', '.join(METHODS)}")
    count = {"questions": 0, "values": 0}
    first_entropy: list[float] = []
    rejected: set[str] = set()  # bayes: the "no" answers of every round (several missing constraints)
    constraints = tuple(known)
    outcome = check(constraints)
    yield Run(0, constraints, outcome)

    def done(reason: str, rounds: int) -> ParsecResult:
        return ParsecResult(constraints, reason in ("repaired", "already_fine"), reason, count["questions"],
                            count["values"], rounds, first_entropy[0] if first_entropy else None)

    if outcome.planned and outcome.success:
        return done("already_fine", 0)
    lifted = {v.name for v in vocab.values if v.lifted}
    for rnd in range(1, max_rounds + 1):
        text = yield Explain(rnd)
        evidence, scores, guessing, possible = read_round(tree, processor, str(text or ""), method, epsilon,
                                                          constraints, useless)
        top = tuple(sorted(((n, s) for n, s in scores.items() if s > 0), key=lambda x: -x[1])[:5])
        useful = possible if plan_ties and not guessing else None  # ties
        skip = frozenset(c.signature for c in constraints if not set(c.args) & lifted)
        walk: Generator[Confirm, str, Constraint | None]
        entropy = None
        if method == "bayes":
            prior = bayes_prior(scores, tree_prior(tree), guessing=guessing, possible=possible, skip=skip,
                                temperature=temperature, base_weight=base_weight)
            entropy = entropy_bits(prior)
            first_entropy.append(entropy)
            walk = BayesSearch(tree, prior, scores, useful, rejected).run()
        else:
            walk = Search(tree, vocab, scores, method, guessing, skip, useful).run()
        yield Ranked(rnd, evidence, guessing, method != "tree", top, scores, useful, entropy)
        answer: Any = None  # the first send starts the walk
        try:
            while True:
                question = walk.send(answer)
                count["questions"] += 1
                answer = yield question
        except StopIteration as stop:
            found = stop.value
        if found is None:
            yield Note("exhausted", {"round": rnd})
            return done("exhausted", rnd)
        tries, reask = 0, cast("dict[int, float]", {})
        stated = str(text or "") if method == "bayes" else None  # bayes: a number the explanation gives is not asked
        while True:
            grounded = yield from _ground(found, vocab, count, reask, stated)
            stated = None  # a stated number that cannot be planned is asked for
            if grounded is None:  # the user took back the "yes": nothing to add this round
                yield Note("withdrawn", {"constraint": found})
                break
            trial = tuple(c for c in constraints if c.signature != grounded.signature) + (grounded,)
            outcome = check(trial)
            if outcome.planned:
                break
            tries += 1
            yield Note("infeasible", {"constraint": grounded, "outcome": outcome})
            if not set(found.args) & lifted or tries >= value_tries:
                grounded = None
                break
            reask = dict(grounded.numbers)
        if grounded is None:
            continue
        constraints = trial
        yield Note("added", {"constraint": grounded})
        yield Run(rnd, constraints, outcome)
        if outcome.success:
            return done("repaired", rnd)
    yield Note("gave_up", {"rounds": max_rounds})
    return done("rounds", max_rounds)


def read_round(tree: ParsecTree, processor: FeedbackProcessor, text: str, method: str, epsilon: float,
               constraints: tuple[Constraint, ...] = (), useless: Useless | None = None,
               ) -> tuple[Evidence, dict[str, float], bool, frozenset[str] | None]:
    """What a round makes of an explanation: the evidence, the nodes' scores, whether it is guessing
    (nothing matched), and the constraints that could change the plan (None: not used).

    ``bayes`` counts a relation's word alone ("keep it *vertical*") and uses the planner's test
    (``useless``) even when guessing: what cannot change the failing plan cannot repair it, whatever
    the words. The thesis's rankings use the test for ties when the words matched, Tree never.
    """
    bayes = method == "bayes"
    evidence = processor.process(text)
    scores = score_tree(tree, evidence, epsilon, relations_alone=bayes)
    guessing = not (evidence.informative or (bayes and evidence.names_a_relation))
    possible = None
    if useless is not None and (bayes or (method != "tree" and not guessing)):
        leaves = cast("tuple[Constraint, ...]", tuple(tree.nodes[nid].constraint for nid in tree.leaves()))  # leaves hold one
        possible = frozenset(c.signature for c in leaves) - useless(constraints, leaves)
    return evidence, scores, guessing, possible


def _ground(found: Constraint, vocab: Vocabulary, count: dict[str, int], reask: dict[int, float],
            stated: str | None = None) -> Generator[AskValue | Note, Any, Constraint | None]:
    """Ask for each lifted argument's number until it parses and is in range.

    ``reask`` holds numbers that made planning impossible: those are asked again, saying why.
    Sent ``NO``, it returns None: the user withdraws the constraint (a "yes" given by mistake
    must not trap them in a question only a number can end). ``stated``: the explanation, whose
    number with a unit of the argument's type ("at least 40 cm") is taken without asking, when it
    is in range and the constraint has one lifted argument (a ``stated`` note says so).
    """
    out = Constraint(found.function, found.args)
    lifted = [p for p, name in enumerate(found.args) if vocab.value(name).lifted]
    for position, name in enumerate(found.args):
        value = vocab.value(name)
        if not value.lifted:
            continue
        ptype = vocab.type(value.type)
        if stated is not None and len(lifted) == 1 and ptype.unit:
            number = stated_quantity(stated, ptype.unit)
            if number is not None and (ptype.minimum is None or number >= ptype.minimum) and (
                    ptype.maximum is None or number <= ptype.maximum):
                out = out.grounded(position, number)
                yield Note("stated", {"constraint": out, "position": position, "value": number})
                continue
        problem, parsed = ("infeasible", reask[position]) if position in reask else (None, None)
        said = None
        while True:
            count["questions"] += 1
            count["values"] += 1
            text = yield AskValue(out, position, ptype, problem, parsed, said)
            if text == UNSURE:
                problem, parsed, said = "dont_know", None, None
                continue
            if text == NO:
                return None
            said = str(text or "")
            number, problem, parsed = ground(said, ptype.unit or "", ptype.minimum, ptype.maximum)
            if number is not None:
                out = out.grounded(position, number)
                break
    return out
