"""SPEAR, Algorithms 2 and 3 (thesis 3.2.4.4): which states to tell the novice about, and in what words.

Algorithm 2 rolls the novice's policy (from their believed reward R_h) forward in the true world,
accumulating the true reward, and records the first state where the running reward falls to the
threshold R_L: that transition's true reward is what the novice is missing. Collected over k
rollouts (k > 1 in stochastic worlds), these states are S-bar. Algorithm 3 takes the desired
trajectory O-bar (the most likely path of the best policy the novice could then have) and solves
SPEAR-IP for the cheapest predicate cover of S-bar that stays off O-bar.

With ``reveal`` (the evacuation coach), S-bar also has a positive part: when the novice, told about
S-bar, would still have no way to a goal (it knows only the exit that burns), the goals the desired
path needs and the novice's belief lacks are positive discrepancies (thesis 3.2: R_h differs from R
along what matters). O-bar is then planned with them known, and they are returned as ``revealed``
for the coach to name ("the back door is clear, head there"). A desired path that reaches no goal
counts as "no alternative path" from the first round. See docs/spear.md (deviations).

Case 3 (the cover must overlap O-bar, objective >= L) triggers the re-penalise-and-retry loop of
Algorithm 2, lines 20-28: the overlapping states are penalised and the desired policy recomputed,
so that the new O-bar avoids them, and the cover is solved again, until case 1 or 2. The thesis
penalises them in R and restarts; a literal restart leaves pi_h* and so O-bar unchanged, so here
the penalty is applied to the desired policy directly — the novice, once told, will avoid every
covered state anyway, so O-bar is the path that avoids them. See docs/spear.md.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any, Protocol, cast

import numpy as np

from coachbot.explain.spear_ip import CoverResult, solve_spear_ip
from coachbot.planning import TabularMDP
from coachbot.planning.rollout import most_likely_rollout


class SpearWorld(Protocol):
    """What SPEAR needs of a domain: the true MDP, and policies of beliefs about its rewards.

    A belief is any hashable value; ``with_bad_states`` returns the belief after hearing "there is a
    bad reward in these states", and ``diverges`` says whether the believed reward of reaching a state
    differs from the true one (only such states are worth an update).
    """

    mdp: TabularMDP

    def policy(self, belief: Any) -> np.ndarray: ...

    def with_bad_states(self, belief: Any, states) -> Any: ...

    def diverges(self, belief: Any, state: int) -> bool: ...

    def is_goal(self, state: int) -> bool: ...


class PositiveSpearWorld(SpearWorld, Protocol):
    """What ``spear(..., sign=+1)`` needs on top of :class:`SpearWorld` (positive updates).

    ``true_belief`` is the belief that matches the true rewards (its policy is pi*), ``undervalues``
    says the novice misses a good reward at a state, and ``is_good`` says a state truly rewards well.
    """

    true_belief: Any

    def with_good_states(self, belief: Any, states) -> Any: ...

    def undervalues(self, belief: Any, state: int) -> bool: ...

    def is_good(self, state: int) -> bool: ...


@dataclass(frozen=True)
class SpearResult:
    """The outcome of one SPEAR call.

    Attributes:
        case: 0 nothing to say (S-bar empty), 1 low-cost cover, 2 no cover, 3 cover overlapping the
            desired path even after retries.
        targets: S-bar, the states to correct.
        desired: O-bar of the last round.
        cover: The last SPEAR-IP result (None when case 0).
        claimed: States the cover names (what the update says is bad).
        rounds: SPEAR-IP solves (1 + case-3 retries).
        penalised: States penalised by the case-3 loop.
        rollouts: The cumulative true reward of each of the k novice rollouts when it stopped.
        revealed: Goal states the desired path needs that the novice doesn't know (``reveal``).
        no_alternative: True when no desired path reaches a goal, from the first round on.
    """

    case: int
    targets: tuple[int, ...]
    desired: tuple[int, ...]
    cover: CoverResult | None
    claimed: tuple[int, ...] = ()
    rounds: int = 0
    penalised: tuple[int, ...] = ()
    rollouts: tuple[float, ...] = field(default_factory=tuple)
    revealed: tuple[int, ...] = ()
    no_alternative: bool = False

    @property
    def speaks(self) -> bool:
        """Whether there is anything to say: states to correct, or a goal to show."""
        return self.case != 0 or bool(self.revealed)

    def numbers(self) -> dict[str, Any]:
        """The figures behind the decision, for the log and for "why?"."""
        c = self.cover
        return {
            "case": self.case, "targets": len(self.targets), "rounds": self.rounds, "penalised": len(self.penalised),
            "objective": None if c is None or c.objective is None else round(float(c.objective), 3),
            "cost": None if c is None else round(float(c.cost), 3), "overlap": None if c is None else c.overlap,
            "approximate": False if c is None else c.approximate, "solver": None if c is None else c.solver,
            "rollout_returns": [round(r, 3) for r in self.rollouts],
            "revealed": len(self.revealed), "no_alternative": self.no_alternative,
        }


def divergent_states(world: SpearWorld, belief: Any, start: int, threshold: float, *, k: int = 1,
                     rng: np.random.Generator | None = None, max_steps: int = 1_000,
                     retrain: bool = False) -> tuple[list[int], list[float]]:
    """Algorithm 2, lines 3-16: roll the novice's policy out k times and collect S-bar.

    With ``rng`` None the rollout takes the most likely outcome (deterministic worlds, k = 1);
    otherwise outcomes are sampled. A crossing state joins S-bar only if the novice's belief about
    it is wrong (``world.diverges``): a long but correctly understood route needs no correction.

    With ``retrain`` each rollout's policy is trained on R_h* so far (line 5 read as retraining on
    the reward that line 15 corrects), so up to k deterministic rollouts find successive crossings:
    told about the first, the novice would run into the next. A rollout that adds nothing ends it.

    Returns:
        S-bar (in order of discovery) and each rollout's cumulative true reward when it stopped.
    """
    mdp = world.mdp
    policy = world.policy(belief)
    targets: list[int] = []
    returns: list[float] = []
    for _ in range(k if rng is not None or retrain else 1):
        if retrain and targets:
            policy = world.policy(world.with_bad_states(belief, targets))
        found = len(targets)
        s, total = start, 0.0
        for _ in range(max_steps):
            if mdp.terminal[s]:
                break
            a = int(policy[s])
            p = mdp.probs[a, s]
            o = int(np.argmax(p)) if rng is None else int(rng.choice(p.shape[0], p=p))
            nxt = int(mdp.next_states[a, s, o])
            total += float(mdp.rewards[a, s, o])
            s = nxt
            if total <= threshold:
                if world.diverges(belief, s) and s not in targets:
                    targets.append(s)
                break
        returns.append(total)
        if retrain and rng is None and len(targets) == found:
            break  # deterministic: every further rollout would repeat this one
    return targets, returns


def desired_path(world: SpearWorld, belief: Any, start: int, max_steps: int = 1_000) -> tuple[int, ...]:
    """Algorithm 3, lines 3-7: O-bar, the most likely path of the policy of ``belief`` from ``start``."""
    return most_likely_rollout(world.mdp, world.policy(belief), start, max_steps=max_steps).states


def missing_goals(world: PositiveSpearWorld, belief: Any, start: int, max_steps: int = 1_000) -> tuple[int, ...]:
    """The goals the novice holding ``belief`` needs to be shown: S-bar's positive part.

    Empty when the belief's own plan reaches a goal in the true world. Otherwise the plan is made
    again with every goal the belief lacks known; if that plan reaches a goal, the goals on it that
    the belief lacks are returned (an exit it never found), else nothing (no goal can help).
    """
    n = world.mdp.n_states
    if world.is_goal(desired_path(world, belief, start, max_steps)[-1]):
        return ()
    unknown = [s for s in range(n) if world.is_good(s) and world.undervalues(belief, s)]
    if not unknown:
        return ()
    path = desired_path(world, world.with_good_states(belief, unknown), start, max_steps)
    if not world.is_goal(path[-1]):
        return ()
    return tuple(dict.fromkeys(s for s in path[1:] if world.undervalues(belief, s)))


def spear(world: SpearWorld, belief: Any, start: int, matrix, costs: np.ndarray, *, threshold: float, k: int = 1,
          rng: np.random.Generator | None = None, L: float = 1e4, max_rounds: int = 8, time_limit: float = 2.0,
          solver: str = "auto", max_steps: int = 1_000, sign: int = -1, retrain: bool = False,
          reveal: bool = False) -> SpearResult:
    """Run SPEAR (Algorithms 2 and 3) from state ``start`` for a novice holding ``belief``.

    Args:
        world: The domain (see :class:`SpearWorld`).
        belief: The coach's estimate of the novice's reward belief (R_h).
        start: The current state s_c.
        matrix: The predicates: a ``PredicateSet`` (its cached row form is reused across retries) or
            a state-by-predicate boolean matrix.
        costs: Predicate costs.
        threshold: R_L.
        k: Rollouts (used when ``rng`` is given, for stochastic worlds).
        rng: Generator for sampled rollouts; None for most-likely (deterministic) rollouts.
        L: The overlap penalty of SPEAR-IP.
        max_rounds: Cap on case-3 retries.
        sign: -1 (default) for a negative update ("there's a bad reward in ..."); +1 for a positive
            one, SPEAR-IP inverted as thesis 3.2.4.3 allows (see :func:`spear_positive`).
        retrain: Retrain the novice's policy on R_h* between the k rollouts (see
            :func:`divergent_states`); False keeps Algorithm 2 as the evacuation coach runs it.
        reveal: Also find S-bar's positive part (:func:`missing_goals`) when the rollouts fall to R_L
            and the novice, told about S-bar, would reach no goal; needs a :class:`PositiveSpearWorld`.

    Example:
        A novice heading for a fire: ``spear(world, belief, s, preds.matrix, costs, threshold=-50)``
        returns case 1 with a cover such as ``{room:kitchen}`` whose states are all off the safe path.
    """
    if sign not in (-1, 1):
        raise ValueError(f"sign must be -1 (negative update) or +1 (positive update), got {sign!r}")
    if sign == 1:
        return spear_positive(cast(PositiveSpearWorld, world), belief, start, matrix, costs, threshold=threshold, k=k,
                              rng=rng, L=L, time_limit=time_limit, solver=solver, max_steps=max_steps)
    targets, returns = divergent_states(world, belief, start, threshold, k=k, rng=rng, max_steps=max_steps,
                                        retrain=retrain)
    corrected = world.with_bad_states(belief, targets)  # R_h*: the novice told only about S-bar
    revealed: tuple[int, ...] = ()
    if reveal and (targets or any(r <= threshold for r in returns)):
        positive = cast(PositiveSpearWorld, world)  # reveal needs one (see the docstring)
        revealed = missing_goals(positive, corrected, start, max_steps)
        if revealed:
            corrected = positive.with_good_states(corrected, revealed)
    if not targets:
        desired: tuple[int, ...] = desired_path(world, corrected, start, max_steps) if revealed else ()
        return SpearResult(0, (), desired, None, rollouts=tuple(returns), revealed=revealed)
    penalised: list[int] = []
    target_arr = np.asarray(targets, dtype=np.int64)
    cover: CoverResult | None = None
    desired = ()
    good: np.ndarray | None = None  # O-bar of the last round whose desired path reached a goal
    no_alternative = False
    rounds = 0
    for rounds in range(1, max_rounds + 1):  # noqa: B007  (the count is read after the loop)
        desired_belief = world.with_bad_states(corrected, penalised) if penalised else corrected
        path = desired_path(world, desired_belief, start, max_steps)
        avoid = np.asarray([s for s in path if s != start], dtype=np.int64)
        if not world.is_goal(path[-1]):
            no_alternative = True
            if good is None:
                # No desired path reaches a goal, even in the first round: there is no path the cover
                # could block, so it only has to cover S-bar.
                desired = path
                cover = solve_spear_ip(matrix, target_arr, np.zeros(0, np.int64), costs, L=L,
                                       time_limit=time_limit, solver=solver)
                break
            # Penalising the overlap left no way to a goal: there is no alternative desired path.
            # Keep the last one and allow only predicates that stay off it (the IP's hard variant).
            cover = _solve_off_path(matrix, target_arr, good, costs, L=L, time_limit=time_limit, solver=solver)
            break
        desired, good = path, avoid
        cover = solve_spear_ip(matrix, target_arr, avoid, costs, L=L, time_limit=time_limit, solver=solver)
        if cover.case != 3:
            break
        claimed = _claimed(matrix, cover.selected)
        overlap = [s for s in avoid.tolist() if s in claimed and s not in penalised]
        if not overlap:
            break
        penalised.extend(overlap)
    assert cover is not None
    claimed_states = tuple(sorted(_claimed(matrix, cover.selected))) if cover.case != 2 else ()
    return SpearResult(cover.case, tuple(targets), desired, cover, claimed_states, rounds, tuple(penalised),
                       tuple(returns), revealed, no_alternative)


def spear_positive(world: PositiveSpearWorld, belief: Any, start: int, matrix, costs: np.ndarray, *,
                   threshold: float, k: int = 1, rng: np.random.Generator | None = None, L: float = 1e4,
                   time_limit: float = 2.0, solver: str = "auto", max_steps: int = 1_000) -> SpearResult:
    """SPEAR for a positive update: tell the novice where a good reward is that it doesn't know of.

    SPEAR-IP inverted (thesis 3.2.4.3, "this can be inverted for positive reinforcement"):

    1. Algorithm 2's rollouts decide *whether* to speak: only if some rollout of the novice's policy
       falls to R_L.
    2. O-bar is the most likely path of pi* (the policy of ``world.true_belief``), and S-bar its good
       states the novice undervalues: the rewards it would collect on the desired path.
    3. The overlap term of Eq. 3.1 covers the states that are *not* good: calling one of them good
       would lure the novice to it, as calling a desired-path state bad would repel it.

    There is no case-3 retry: penalising not-good states never changes pi*, so there is no
    alternative desired path; a case-3 cover (the least-overlapping one) is returned as it is.

    Example:
        A navigator who doesn't know the blue cells pay: ``spear_positive(world, belief, s, preds,
        preds.costs, threshold=-25)`` gives case 1 with the cover ``{colour:blue}``.
    """
    _, returns = divergent_states(world, belief, start, threshold, k=k, rng=rng, max_steps=max_steps)
    if not any(r <= threshold for r in returns):
        return SpearResult(0, (), (), None, rollouts=tuple(returns))
    desired = desired_path(world, world.true_belief, start, max_steps)
    targets = tuple(dict.fromkeys(s for s in desired[1:] if world.undervalues(belief, s)))
    if not targets:
        return SpearResult(0, (), desired, None, rollouts=tuple(returns))
    n = world.mdp.n_states
    good = np.fromiter((world.is_good(s) for s in range(n)), dtype=bool, count=n)
    cover = solve_spear_ip(matrix, np.asarray(targets, dtype=np.int64), np.flatnonzero(~good), costs, L=L,
                           time_limit=time_limit, solver=solver)
    claimed = tuple(sorted(_claimed(matrix, cover.selected))) if cover.case != 2 else ()
    return SpearResult(cover.case, targets, desired, cover, claimed, 1, (), tuple(returns))


def _solve_off_path(matrix, targets: np.ndarray, path: np.ndarray, costs: np.ndarray, **kw) -> CoverResult:
    """SPEAR-IP over only the predicates that hold on no state of ``path`` (case 2 if they can't cover)."""
    csc = getattr(matrix, "matrix", matrix).tocsc()
    on_path = np.asarray(csc[path, :].sum(axis=0)).ravel() > 0 if len(path) else np.zeros(csc.shape[1], bool)
    cols = np.flatnonzero(~on_path)
    cover = solve_spear_ip(csc[:, cols], targets, path, np.asarray(costs)[cols], **kw)
    return replace(cover, selected=tuple(sorted(int(cols[j]) for j in cover.selected)))


def _claimed(matrix, selected) -> set[int]:
    if not len(selected):
        return set()
    sub = getattr(matrix, "matrix", matrix)[:, list(selected)]
    return set(np.flatnonzero(np.asarray(sub.sum(axis=1)).ravel() > 0).tolist())
