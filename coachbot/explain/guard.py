"""The coach's guard: an update that changes the person's plan is spoken only if that plan does better.

Before speaking, each candidate update is applied to the coach's estimate of the person's belief, the
re-planned policy is rolled out in the true world (its exact expected return over the steps left,
:func:`coachbot.planning.expected_return`), and the candidate is kept only if that return is higher
than the return of saying nothing. Candidates are tried in order (the condition's own style first,
then more literal ones). A candidate that improves and is *preferred* (its re-planned route reaches
the goal) is taken at once; otherwise the first that improves at all, so that a return that is only
less bad (a sooner end in another fire) is said only when nothing better can be. When none helps the
coach stays silent, and the numbers of every candidate tried are logged with the decision.

Example:
    >>> pick, tried = first_improving(["vague", "exact"], -400.0, {"vague": -400.0, "exact": 71.0}.get, str)
    >>> pick, [t["improves"] for t in tried]
    ('exact', [False, True])
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from typing import Any, TypeVar

T = TypeVar("T")
#: The candidates' update styles per condition style, in order: never vaguer than the condition's own.
FALLBACKS = {"C3": ("C3", "C2", "C1"), "C2": ("C2", "C1"), "C1": ("C1",)}
#: How much higher than silence a return must be to count as better (float noise in expectations).
MARGIN = 1e-6


def first_improving(candidates: Iterable[T], before: float, evaluate: Callable[[T], float],
                    label: Callable[[T], str], prefer: Callable[[T], bool] | None = None,
                    ) -> tuple[T | None, list[dict[str, Any]]]:
    """The first preferred candidate whose re-planned return beats ``before`` (else the first that beats
    it), and a record of each one tried.

    Args:
        candidates: Updates in the order to try them (may be a lazy iterable: it is only consumed
            until a preferred improvement is found).
        before: The true return of the person's current plan (what silence gives).
        evaluate: The true return of the plan after hearing a candidate.
        label: A short name of a candidate for the log ("C3+exit").
        prefer: Whether a candidate's re-planned route reaches the goal; None prefers every one.

    Returns:
        The chosen candidate (None if none improves) and ``[{"style", "after_return", "improves"}, ...]``
        in the order tried (with ``"reaches_goal"`` when ``prefer`` is given), the chosen one marked
        ``"chosen": True``.
    """
    tried: list[dict[str, Any]] = []
    fallback: tuple[T, dict[str, Any]] | None = None
    for candidate in candidates:
        after = float(evaluate(candidate))
        better = after > before + MARGIN
        row = {"style": label(candidate), "after_return": round(after, 3), "improves": better}
        if prefer is not None:
            row["reaches_goal"] = bool(prefer(candidate))
        tried.append(row)
        if better and row.get("reaches_goal", True):
            row["chosen"] = True
            return candidate, tried
        if better and fallback is None:
            fallback = (candidate, row)
    if fallback is None:
        return None, tried
    fallback[1]["chosen"] = True
    return fallback[0], tried


def describe(numbers: dict[str, Any]) -> list[str]:
    """The guard's check in words, for ``coachbot inspect LOG --turn N`` (empty when it did not run)."""
    tried = numbers.get("guard")
    if not tried:
        return []
    lines = [f"checked before speaking: silence scores {numbers.get('before_return', float('nan')):g}"]
    for t in tried:
        verdict = "better than silence" if t["improves"] else "not better than silence"
        if "reaches_goal" in t:
            verdict += ", gets out" if t["reaches_goal"] else ", does not get out"
        lines.append(f"  {t['style']}: {t['after_return']:g} ({verdict}){' <- said' if t.get('chosen') else ''}")
    if not any(t.get("chosen") for t in tried):
        lines.append("  none helps: the coach stays silent")
    return lines
