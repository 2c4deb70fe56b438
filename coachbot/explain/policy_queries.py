"""Policy queries and contrastive rollouts over any tabular MDP: the computations behind the coach's answers.

Hayes and Shah's queries ask about a policy: "when do you go north?" is the set of states where it
takes an action, "what do you do when you're in the kitchen?" the actions it takes in a set of
states. They minimised the region's boolean description with Quine-McCluskey; here it is the
SPEAR-IP integer program (:func:`describe_states`, ``relaxed_update``): the cheapest predicate
cover of the target states that keeps off the states where the policy does something else.

"Why not X?" and "what if X?" roll a named alternative out against the recommendation in the true
MDP (:func:`simulate`). An alternative is a list of :class:`Phase` s, each a policy followed until it
reaches its goal states or has run its steps: the recommendation with some actions overridden
(:func:`overridden`: "a step north first", "throw the mug away"), or a route into some states
followed by the recommendation ("go through the red cells"; the caller plans the route).

States are plain ints; the callers map cells, rooms and objects to them. Pure computation.

Example:
    >>> import numpy as np
    >>> from coachbot.planning import grid_mdp, value_iteration
    >>> enter = np.array([[0., -10., 0., 100.]]); end = np.array([[0, 0, 0, 1]], bool)
    >>> mdp = grid_mdp(np.ones((1, 4), bool), enter_reward=enter, terminal=end, step_reward=-1.0).mdp
    >>> best = value_iteration(mdp).policy
    >>> live = decision_states(mdp)
    >>> states_taking(mdp, best, "east", live)
    ([0, 1, 2], [])
    >>> r = simulate(mdp, [Phase(best)], 0, bad=enter.ravel() < 0)
    >>> r.expected_return, r.steps, r.p_bad
    (87.0, 3.0, 1.0)
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from coachbot.explain.describe import Update, raw_update, relaxed_update
from coachbot.explain.phrasing import Phrasebook
from coachbot.planning import TabularMDP, most_likely_rollout

#: Seconds SPEAR-IP may take for one answer before its best incumbent (or greedy cover) is used.
TIME_LIMIT = 5.0
#: Sampled rollouts per route in a world with slip.
ROLLOUTS = 20


# ---------------------------------------------------------------------- Hayes and Shah's queries
def decision_states(mdp: TabularMDP, exclude: Iterable[int] = (), candidates: Iterable[int] | None = None) -> list[int]:
    """States where a choice is still made: not terminal, not in ``exclude``, and in ``candidates`` if given."""
    skip = {int(s) for s in exclude}
    pool = range(mdp.n_states) if candidates is None else sorted({int(s) for s in candidates})
    return [s for s in pool if not mdp.terminal[s] and s not in skip]


def actions_in(mdp: TabularMDP, policy: np.ndarray, states: Iterable[int], live: Iterable[int]) -> dict[str, list[int]]:
    """The actions ``policy`` takes in ``states`` (those in ``live`` only), each with its states, most used first."""
    alive = set(live)
    out: dict[str, list[int]] = {}
    for s in sorted({int(x) for x in states}):
        if s in alive:
            out.setdefault(mdp.action_names[int(policy[s])], []).append(s)
    return dict(sorted(out.items(), key=lambda kv: (-len(kv[1]), kv[0])))


def states_taking(mdp: TabularMDP, policy: np.ndarray, action: int | str,
                  live: Iterable[int]) -> tuple[list[int], list[int]]:
    """(states of ``live`` where ``policy`` takes ``action``, those where it does not)."""
    a = mdp.action_names.index(action) if isinstance(action, str) else int(action)
    live = list(live)
    return [s for s in live if int(policy[s]) == a], [s for s in live if int(policy[s]) != a]


def states_routing(mdp: TabularMDP, policy: np.ndarray, through: Iterable[int], live: Iterable[int], *,
                   max_steps: int = 1_000) -> tuple[list[int], list[int]]:
    """(states of ``live`` whose most likely route under ``policy`` enters ``through``, the others).

    A start inside ``through`` counts ("when do you go through the kitchen?").
    """
    goal = {int(s) for s in through}
    yes: list[int] = []
    no: list[int] = []
    for s in live:
        r = most_likely_rollout(mdp, policy, s, max_steps=max_steps)
        (yes if goal & set(r.states) else no).append(s)
    return yes, no


def describe_states(predicates, targets: Sequence[int], avoid: Sequence[int], *, coords: np.ndarray | None = None,
                    templates: Phrasebook, time_limit: float = TIME_LIMIT) -> Update | None:
    """SPEAR-IP's description of ``targets`` keeping off ``avoid``; None when there is nothing to describe.

    A cover that claims more wrong states than there are targets says more false than true, so
    the states themselves are listed instead (thesis case 2's raw fallback).
    """
    if not len(targets):
        return None
    update = relaxed_update(predicates, list(targets), list(avoid), coords=coords, time_limit=time_limit,
                            templates=templates)
    if update.overstatement > len(targets):
        return raw_update(list(targets), coords, max_runs=6, templates=templates)
    return update


# ---------------------------------------------------------------------- contrastive rollouts
@dataclass(frozen=True)
class Phase:
    """Follow ``policy`` (an action per state) until a state in ``goal`` is reached (None: to the end),
    or for ``max_steps`` steps (None: no limit)."""

    policy: np.ndarray
    goal: frozenset[int] | None = None
    max_steps: int | None = None


@dataclass(frozen=True)
class RouteStats:
    """What a route gives in the true MDP, over ``samples`` rollouts.

    Attributes:
        expected_return: Mean total (undiscounted) reward.
        steps: Mean number of steps.
        p_bad: Fraction of rollouts that entered a bad state.
        bad_entered: Mean number of bad states entered.
        p_goal: Fraction that ended in a goal state.
        first_bad: The bad state most often entered first (None if none was).
        end: The most common last state.
        samples: Number of rollouts (1 when the most likely one was used).
        reached: Fraction that finished the first phase (reached its goal, or ran its steps).
        goal_end: The goal state most often ended in (None if none was).
    """

    expected_return: float
    steps: float
    p_bad: float
    bad_entered: float
    p_goal: float
    first_bad: int | None
    end: int
    samples: int
    reached: float = 1.0
    goal_end: int | None = None

    def to_data(self) -> dict:
        return {"expected_return": round(self.expected_return, 3), "steps": round(self.steps, 3),
                "p_bad": round(self.p_bad, 3), "bad_entered": round(self.bad_entered, 3),
                "p_goal": round(self.p_goal, 3), "first_bad": self.first_bad, "end": self.end,
                "samples": self.samples, "reached": round(self.reached, 3), "goal_end": self.goal_end}


def overridden(policy: np.ndarray, overrides: dict[int, int]) -> np.ndarray:
    """``policy`` with the action of some states replaced ("throw the mug away", "a step north here")."""
    out = np.array(policy, copy=True)
    for s, a in overrides.items():
        out[int(s)] = int(a)
    return out


def simulate(mdp: TabularMDP, phases: Sequence[Phase], start: int, *, bad: np.ndarray, goal: np.ndarray | None = None,
             max_steps: int = 1_000, rng: np.random.Generator | None = None, k: int = ROLLOUTS) -> RouteStats:
    """Roll ``phases`` out from ``start`` in ``mdp``: the most likely outcomes, or ``k`` samples with ``rng``.

    Args:
        mdp: The true MDP.
        phases: The route (see :class:`Phase`); the last phase runs to the end.
        start: The state it starts from.
        bad: bool ``[S]``, the states that count as a bad outcome when entered.
        goal: bool ``[S]``, the states that count as success when the rollout ends there (default:
            the terminal states that are not bad).
        max_steps: Rollout cap.
        rng: Generator for sampled outcomes (a world with slip); None for the most likely rollout.
        k: Samples with ``rng``.
    """
    bad = np.asarray(bad, dtype=bool)
    goal = mdp.terminal & ~bad if goal is None else np.asarray(goal, dtype=bool)
    runs = [_run(mdp, phases, int(start), bad, max_steps, rng) for _ in range(k if rng is not None else 1)]
    firsts = Counter(f for *_, f, _ in runs if f is not None)
    ends = Counter(r[2] for r in runs)
    goal_ends = Counter(r[2] for r in runs if goal[r[2]])
    return RouteStats(
        expected_return=float(np.mean([r[0] for r in runs])), steps=float(np.mean([r[1] for r in runs])),
        p_bad=sum(1 for r in runs if r[3] > 0) / len(runs), bad_entered=float(np.mean([r[3] for r in runs])),
        p_goal=sum(1 for r in runs if goal[r[2]]) / len(runs),
        first_bad=firsts.most_common(1)[0][0] if firsts else None, end=ends.most_common(1)[0][0],
        samples=len(runs), reached=sum(1 for r in runs if r[5]) / len(runs),
        goal_end=goal_ends.most_common(1)[0][0] if goal_ends else None)


def _run(mdp: TabularMDP, phases: Sequence[Phase], s: int, bad: np.ndarray, cap: int,
         rng: np.random.Generator | None) -> tuple[float, int, int, int, int | None, bool]:
    """One rollout: (total reward, steps, last state, bad states entered, first bad state, finished phase 1)."""
    total, steps, phase, in_phase, n_bad, first = 0.0, 0, 0, 0, 0, None
    reached = phases[0].goal is None
    while steps < cap and not mdp.terminal[s]:
        p = phases[phase]
        done = (p.goal is not None and s in p.goal) or (p.max_steps is not None and in_phase >= p.max_steps)
        if done and phase + 1 < len(phases):
            reached = reached or phase == 0
            phase, in_phase = phase + 1, 0
            continue
        a = int(p.policy[s])
        probs = mdp.probs[a, s]
        j = int(np.argmax(probs)) if rng is None else int(rng.choice(probs.shape[0], p=probs))
        total += float(mdp.rewards[a, s, j])
        s = int(mdp.next_states[a, s, j])
        steps += 1
        in_phase += 1
        if bad[s]:
            n_bad += 1
            first = s if first is None else first
    if phases[0].goal is not None and s in phases[0].goal:
        reached = True
    return total, steps, s, n_bad, first, reached
