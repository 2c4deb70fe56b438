"""Hayes and Shah's policy queries over the MARS recommendation policy, answered with SPEAR-IP covers.

The recommendation policy gives, for every square, what the coach would tell the human to do
there now: a move or the goal action (defuse, dig). "When do you tell me to defuse?" asks for
the squares where it says that; "what do you do when a square is above 50%?" for the actions it
takes in a set of squares. The set is described with SPEAR-IP (``relaxed_update``): the cheapest
cover by predicates of the search state that keeps off the squares where the policy does
something else. The predicates (:func:`search_predicates`):

* the PMF: "squares at X% or more" (a ladder of levels, :data:`LEVELS`) and "squares under 1%";
* the game so far: squares already searched (settled by the goal action), scanned by a drone,
  never scanned, next to a found target;
* the map: its halves and quarters;
* the likely squares (pmf >= :data:`HOT`, at most :data:`MAX_HOT`, likeliest first): the squares
  north / south / east / west of each (half-planes), and the squares in its row or column on each
  side (rays), which is how a policy heading for it moves on an open field.

Pairs of these (``with_composites``) describe intersections ("the part of the squares north of
row 3, column 8 in column 8"). :func:`justification_rule` is the same kind of query about the
coach's other policy: when a change of suggestion is justified (Eq. 6.3-6.4). Pure computation.

Example:
    >>> import numpy as np
    >>> policy = np.array([2, 2, 4, 3, 0])  # east, east, goal, west, (done)
    >>> states_taking(policy, 4, 4), actions_in(policy, [0, 1, 3], ("n", "s", "e", "w", "dig"))
    (([2], [0, 1, 3]), {'e': [0, 1], 'w': [3]})
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from coachbot.explain.describe import Update, raw_update, relaxed_update
from coachbot.explain.phrasing import Phrasebook, phrase
from coachbot.explain.predicates import (
    Predicate,
    PredicateSet,
    from_columns,
    with_composites,
)
from coachbot.search.mars import rollout_to_goal

if TYPE_CHECKING:  # pragma: no cover
    from coachbot.explain.voi import VOIParams
    from coachbot.search.world import SearchWorld

#: Probability levels (percent) of the "squares at X% or more" predicates.
LEVELS = (5, 10, 20, 30, 50, 70, 90)
#: A "likely" square, whose surroundings get predicates of their own.
HOT = 0.3
#: At most this many likely squares get them (the likeliest first).
MAX_HOT = 4
#: Cap on predicates after composites (the cheapest kept), so SPEAR-IP stays quick on a 300-square maze.
MAX_PREDICATES = 500
#: Seconds SPEAR-IP may take for one answer before its best incumbent (or greedy cover) is used.
TIME_LIMIT = 5.0


def states_taking(policy: np.ndarray, action: int, n_states: int) -> tuple[list[int], list[int]]:
    """(squares where ``policy`` takes ``action``, the other squares)."""
    acts = np.asarray(policy[:n_states])
    return np.flatnonzero(acts == action).tolist(), np.flatnonzero(acts != action).tolist()


def actions_in(policy: np.ndarray, states: Iterable[int], names: Sequence[str]) -> dict[str, list[int]]:
    """The actions ``policy`` takes in ``states``, each with its states, most used first."""
    out: dict[str, list[int]] = {}
    for s in sorted({int(x) for x in states}):
        out.setdefault(names[int(policy[s])], []).append(s)
    return dict(sorted(out.items(), key=lambda kv: (-len(kv[1]), kv[0])))


def states_aiming(world: SearchWorld, policy: np.ndarray, goals: Iterable[int],
                  max_len: int = 400) -> tuple[list[int], list[int]]:
    """(squares from which the policy's next goal action lands in ``goals``, the other squares)."""
    goal = {int(g) for g in goals}
    yes: list[int] = []
    no: list[int] = []
    for s in range(world.map.n_states):
        states, _, reached = rollout_to_goal(world.map.succ, policy, s, max_len)
        (yes if reached and states[-1] in goal else no).append(s)
    return yes, no


def hot_squares(pmf: np.ndarray, level: float = HOT, limit: int = MAX_HOT) -> list[int]:
    """The open squares at ``level`` or more, likeliest first (ties: lower state), at most ``limit``."""
    s = np.flatnonzero(pmf >= level)
    return sorted(s.tolist(), key=lambda x: (-float(pmf[x]), x))[:limit]


def search_predicates(world: SearchWorld, scanned: np.ndarray, found: Iterable[int], templates: Phrasebook, *,
                      words: dict[str, str] | None = None, composites: bool = True) -> PredicateSet:
    """The predicates of the current search state (see the module docstring); phrases from ``templates``.

    ``scanned`` marks the squares a drone has read, ``found`` the squares where a target was found;
    ``words`` fills the game's words in the phrases (``target``, ``goal_past``).

    Squares are spoken 1-based ("row 3, column 8"), as everywhere else in the search games.
    """
    m, pmf = world.map, world.pmf
    rows, cols = m.cells[:, 0], m.cells[:, 1]
    h, w = m.shape
    preds: list[Predicate] = []
    columns: list[np.ndarray] = []

    def add(pid: str, key: str, mask: np.ndarray, kind: str = "state", **fields: Any) -> None:
        states = np.flatnonzero(mask)
        if len(states) and not any(np.array_equal(states, c) for c in columns):
            said = dict(words or {}, **fields)
            # The qualifier ("at 30% or more") is what a pair of predicates is phrased from.
            preds.append(Predicate(pid, phrase(key, templates, **said), kind=kind,
                                   locative=phrase(key + "_q", templates, **said)))
            columns.append(states)

    for level in LEVELS:
        add(f"pmf_at_least:{level}", "pred_at_least", pmf >= level / 100 - 1e-9, level=level)
    add("pmf_under:1", "pred_under", pmf < 0.01, level=1)
    settled = np.zeros(m.n_states, bool)
    settled[list(world.settled)] = True
    add("settled", "pred_settled", settled)
    add("scanned", "pred_scanned", np.asarray(scanned, bool) & ~settled)
    add("unscanned", "pred_unscanned", ~np.asarray(scanned, bool) & ~settled)
    found = sorted(int(s) for s in found)
    if found:
        near = np.zeros(m.n_states, bool)
        for s in found:
            near[m.succ[:, s]] = True
        near[found] = False
        add("near_found", "pred_near_found", near)
    north, west = rows * 2 < h, cols * 2 < w
    sides = {"north": north, "south": ~north, "east": ~west, "west": west}
    for side, mask in sides.items():
        add(f"half:{side}", "pred_half", mask, side=side)
    for v in ("north", "south"):
        for hz in ("east", "west"):
            add(f"quadrant:{v}-{hz}", "pred_quarter", sides[v] & sides[hz], side=f"{v}-{hz}")
    for g in hot_squares(pmf):
        r, c = m.cell_of(g)
        at: dict[str, Any] = dict(row=r + 1, col=c + 1)
        for side, mask in (("north", rows < r), ("south", rows > r), ("east", cols > c), ("west", cols < c)):
            add(f"{side}_of:{r},{c}", "pred_side_of", mask, side=side, **at)
        for side, mask in (("north", (cols == c) & (rows < r)), ("south", (cols == c) & (rows > r)),
                           ("east", (rows == r) & (cols > c)), ("west", (rows == r) & (cols < c))):
            add(f"ray_{side}:{r},{c}", "pred_ray", mask, side=side, **at)
        add(f"square:{r},{c}", "pred_square", np.arange(m.n_states) == g, **at)
    base = from_columns(preds, columns, m.n_states)
    if not composites:
        return base
    both = with_composites(base, 2, max_predicates=max(len(base), MAX_PREDICATES), templates=templates)
    # A pair reads "the squares at 30% or more and in the west half of the map" (SPEAR's joiners
    # are for rooms and halves of a building).
    quals = {p.id: p.locative for p in base.predicates}
    pairs = [p if not p.parts else Predicate(p.id, phrase("pred_both", templates, a=quals[p.parts[0]],
                                                          b=quals[p.parts[1]]), p.cost, p.parts, p.kind)
             for p in both.predicates]
    return from_columns(pairs, [both.states_of(j) for j in range(len(both))], m.n_states)


def describe(world: SearchWorld, pset: PredicateSet, targets: list[int], avoid: list[int],
             templates: Phrasebook) -> Update | None:
    """SPEAR-IP's description of ``targets`` keeping off ``avoid``; None when there is nothing to describe.

    A cover that claims more wrong squares than there are targets says more false than true, so
    the squares themselves are listed instead (1-based), as the evacuation answers do.
    """
    if not targets:
        return None
    spoken = world.map.cells + 1
    update = relaxed_update(pset, targets, avoid, coords=spoken, time_limit=TIME_LIMIT, templates=templates)
    if update.overstatement > len(targets) or update.style == "C1":
        return raw_update(targets, spoken, max_runs=6, templates=templates)
    return update


def justification_rule(voi: VOIParams) -> dict[str, float | str | int]:
    """When the coach justifies a change of suggestion, as thresholds on D and T (Eq. 6.3-6.4).

    ``V(J) = max(alpha D, beta T, gamma D + kappa T)`` beats ``C(J)`` iff ``D > C / alpha`` or
    ``T > C / beta`` or ``gamma D + kappa T > C``. Returns the strategy and those thresholds
    (``inf`` when a weight is 0: that term alone never justifies).

    Example:
        >>> from coachbot.explain.voi import VOIParams
        >>> r = justification_rule(VOIParams(alpha=0.5, beta=1.0, gamma=0.3, kappa=0.7, cost=1.5))
        >>> r["d_alone"], r["t_alone"], r["t_at_d1"]
        (3.0, 1.5, 1.7143)
    """
    c = voi.cost

    def over(x: float) -> float:
        return round(c / x, 4) if x > 0 else float("inf")

    # With D = 1 (a one-point reward gap), the path gap the combined term needs.
    t_at_d1 = round((c - voi.gamma) / voi.kappa, 4) if voi.kappa > 0 else float("inf")
    return {"strategy": voi.timing, "every": voi.every, "cost": c, "d_alone": over(voi.alpha),
            "t_alone": over(voi.beta), "gamma": voi.gamma, "kappa": voi.kappa, "t_at_d1": max(0.0, t_at_d1)}


__all__ = ["HOT", "LEVELS", "actions_in", "describe", "hot_squares", "justification_rule", "search_predicates",
           "states_aiming", "states_taking"]
