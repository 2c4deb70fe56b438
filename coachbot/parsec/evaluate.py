"""The evaluation of thesis 4.4.2: each method, each explanation, many trials with shuffled child order.

Shuffling the children of every node before ranking removes the luck of a favourable order
among nodes with equal scores. Every method sees the same shuffles for the same explanation
(the trial generator is seeded from the seed and the explanation's row), so differences between
methods are not differences in luck.

Example (with a one-constraint vocabulary)::

    >>> from coachbot.parsec.vocabulary import Entry, Function, ParamType, Value, Vocabulary
    >>> from coachbot.parsec.tree import build_tree
    >>> from coachbot.parsec.language import FeedbackProcessor, LanguageSettings
    >>> from coachbot.parsec.oracle import Oracle
    >>> from types import SimpleNamespace as NS
    >>> import numpy as np
    >>> v = Vocabulary((Function("upright", ("objects",)),), (ParamType("objects", "an object", Entry()),),
    ...                (Value("cup", "objects", "the cup", Entry(("cup",))), Value("bowl", "objects", "", Entry())))
    >>> setup = Setup(build_tree(v), v, lambda cs: NS(planned=True, success=bool(cs)),
    ...               FeedbackProcessor(v, LanguageSettings()))
    >>> oracle = Oracle(v.constraint("upright(cup)"), {"cup": "objects", "bowl": "objects"}, "the cup!")
    >>> s = summarize(run_trials(setup, oracle, "tree-nlp", 10, np.random.default_rng(0)))
    >>> s["mean_questions"], s["repaired"]
    (1.0, True)
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from coachbot.parsec.language import FeedbackProcessor
from coachbot.parsec.loop import CheckResult, ParsecResult, Useless, parsec, read_round
from coachbot.parsec.prior import Example, tree_prior
from coachbot.parsec.oracle import Oracle, drive
from coachbot.parsec.tree import ParsecTree
from coachbot.parsec.vocabulary import Constraint, Vocabulary


@dataclass(frozen=True)
class Setup:
    """Everything a trial needs besides the user: tree, vocabulary, planner check, feedback processing,
    and (optionally) the planner's test of which constraints could change the plan, for ties."""

    tree: ParsecTree
    vocab: Vocabulary
    check: Callable[[tuple[Constraint, ...]], CheckResult]
    processor: FeedbackProcessor
    epsilon: float = 0.01
    max_rounds: int = 4
    useless: Useless | None = None
    plan_ties: bool = True


def run_trials(setup: Setup, oracle: Oracle, method: str, trials: int, rng: np.random.Generator) -> list[ParsecResult]:
    """``trials`` runs of PARSEC with ``method``, each on a freshly shuffled tree, answered by ``oracle``."""
    out = []
    for _ in range(trials):
        loop = parsec(setup.tree.shuffled(rng), setup.vocab, setup.check, setup.processor, method=method,
                      epsilon=setup.epsilon, max_rounds=setup.max_rounds, useless=setup.useless, plan_ties=setup.plan_ties)
        out.append(drive(loop, oracle.answer))
    return out


def summarize(results: Sequence[ParsecResult]) -> dict:
    """Mean, sd, min and max questions over trials, and whether every trial's repaired plan succeeded.

    For the ``bayes`` method also the prior's entropy H (bits, first round) and ``ratio``: the mean
    number of yes/no questions (value questions left out) over H, the bound they cannot beat on
    average when the target is drawn from the prior.
    """
    q = np.array([r.questions for r in results], dtype=float)
    return {**entropy_fields(results),
        "mean_questions": round(float(q.mean()), 4) if len(q) else None,
        "sd": round(float(q.std(ddof=1)), 4) if len(q) > 1 else 0.0,
        "min": int(q.min()) if len(q) else None,
        "max": int(q.max()) if len(q) else None,
        "trials": len(results),
        "repaired": bool(results) and all(r.repaired for r in results),
        "repaired_trials": sum(r.repaired for r in results),
        "value_questions": round(float(np.mean([r.value_questions for r in results])), 4) if results else None,
    }


def entropy_fields(results: Sequence[ParsecResult]) -> dict:
    """``entropy_bits``, ``yes_no_questions`` and ``ratio`` when the results carry a prior's entropy, else {}."""
    h = [r.entropy for r in results if r.entropy is not None]
    if not h:
        return {}
    yes_no = float(np.mean([r.questions - r.value_questions for r in results]))
    mean_h = float(np.mean(h))
    return {"entropy_bits": round(mean_h, 4), "yes_no_questions": round(yes_no, 4),
            "ratio": round(yes_no / mean_h, 4) if mean_h > 0 else None}


def prior_example(setup: Setup, explanation: str, target: Constraint) -> Example:
    """How the ``bayes`` prior of a first round sees ``explanation`` when ``target`` is the answer
    (for :func:`~coachbot.parsec.prior.fit_prior`)."""
    _, scores, guessing, possible = read_round(setup.tree, setup.processor, explanation, "bayes", setup.epsilon,
                                               useless=setup.useless)
    base = tree_prior(setup.tree)
    return Example({k: scores[k] for k in base}, target.signature, base, guessing, possible)


def trial_rng(seed: int, row: int) -> np.random.Generator:
    """The shuffles for one explanation row: the same for every method (common random numbers)."""
    return np.random.default_rng([seed, row])
