"""The SPEAR coach of the study scenarios (navigation, fire rescue, cleaning): when to speak, and what.

Each turn the coach rolls the agent's believed plan forward in the true world (Algorithm 2). For each
update sign the domain allows, in its order, it runs SPEAR: a negative update when the running
reward falls to R_L at a bad state the agent doesn't know of ("there's a bad reward in ..."), a
positive one when the plan falls to R_L and the best plan collects good rewards the agent doesn't
know of ("there's a good reward in ..."). The first sign with something to say wins. The update is
given in the condition's style (C1 raw, C2 exact, C3 relaxed: thesis 3.2.6.2) and every number
behind it is recorded for "why?".

Nothing is said before it is checked (:mod:`coachbot.explain.guard`): the agent's re-planned policy
under each candidate update is rolled out in the true world, and an update is spoken only when that
true return beats silence. The candidates are the condition's style, then the more literal ones (C2,
then C1); a sign none of whose candidates helps gives way to the next sign, and when nothing helps
the coach stays silent (``no_improvement``) with the numbers of every candidate in the log.

Worlds are :class:`~coachbot.sim.reward_belief.BeliefWorld` s; the evacuation coach is
:mod:`coachbot.scenarios.evacuation.coach`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from coachbot.dialogue.templates import spear_templates
from coachbot.explain.describe import Update, exact_update, raw_update, relaxed_update
from coachbot.explain.guard import FALLBACKS, first_improving
from coachbot.explain.predicates import PredicateSet
from coachbot.explain.spear import SpearResult, spear
from coachbot.sim.reward_belief import BeliefWorld, RewardBelief

#: Update style per coach condition (thesis 3.2.6.2).
STYLES = {"coach": "C3", "baseline": "C3", "exact": "C2", "raw": "C1", "silent": "C3"}
SIGN_NAMES = {-1: "negative", 1: "positive"}


@dataclass(frozen=True)
class SpearDecision:
    """A speak-or-stay-silent decision with its reasons.

    Attributes:
        speak: Whether the coach speaks an update now.
        reason: ``spear_update``, ``no_cover`` (case 2, said with the raw states), ``plan_ok`` (the
            plan never falls to R_L), ``nothing_to_say`` (it does, but SPEAR finds nothing to
            correct), ``no_improvement`` (no candidate update makes the true return better than
            silence) or ``condition_silent``.
        sign: -1 negative update, +1 positive, 0 none.
        numbers: The figures behind it (plan return, its lowest running score, R_L, SPEAR's case and
            cover, over- and understatement, the plan's return after the update, the best possible).
        plan: The agent's believed plan rolled out in the true world (states).
        targets: S-bar.
        claimed: The states the update names.
        update: The update to say, if any.
    """

    speak: bool
    reason: str
    sign: int = 0
    numbers: dict[str, Any] = field(default_factory=dict)
    plan: tuple[int, ...] = ()
    targets: tuple[int, ...] = ()
    claimed: tuple[int, ...] = ()
    update: Update | None = None

    def silenced(self) -> "SpearDecision":
        """The same decision, not spoken (the ``silent`` condition)."""
        return SpearDecision(False, "condition_silent" if self.speak else self.reason, self.sign, self.numbers,
                             self.plan, self.targets, self.claimed, self.update)

    def to_data(self, label) -> dict[str, Any]:
        """JSON-ready, with states written as ``label(state)`` (a cell, an object-location pair)."""
        data: dict[str, Any] = {"speak": self.speak, "reason": self.reason, "numbers": dict(self.numbers)}
        if self.sign:
            data["sign"] = SIGN_NAMES[self.sign]
        if self.targets:
            data["targets"] = [list(label(s)) for s in self.targets]
        if self.update is not None:
            data["update"] = {"style": self.update.style, "dnf": self.update.dnf,
                              "predicates": list(self.update.predicates)}
        return data


def crossing_step(rewards, threshold: float) -> int | None:
    """The first step (1-based) at which the running sum of ``rewards`` falls to ``threshold``, or None."""
    running = np.cumsum(np.asarray(rewards, dtype=float))
    hit = np.flatnonzero(running <= threshold)
    return int(hit[0]) + 1 if len(hit) else None


def decide(world: BeliefWorld, predicates: PredicateSet, belief: RewardBelief, state: int, *, threshold: float,
           signs=(-1, 1), style: str = "C3", k: int = 1, retrain: bool = False,
           rng: np.random.Generator | None = None, max_steps: int = 1_000,
           coords: np.ndarray | None = None, horizon: int | None = None) -> SpearDecision:
    """Decide whether to tell the agent at ``state``, holding ``belief``, about a reward it has wrong.

    Args:
        world: The true world.
        predicates: The domain's predicates (composites included).
        belief: The coach's estimate of the agent's belief.
        state: Where the agent is.
        threshold: R_L.
        signs: Update signs to try, in order (-1 negative, +1 positive).
        style: ``C3`` relaxed cover, ``C2`` exact cover, ``C1`` raw states.
        k: Algorithm 2's rollouts (sampled with ``rng`` in a stochastic world; see ``retrain``).
        retrain: Retrain the agent's policy on R_h* between deterministic rollouts.
        rng: Generator for sampled rollouts (stochastic worlds); None for most-likely rollouts.
        max_steps: Rollout cap.
        coords: Per-state coordinates for C1's raw description (a grid's ``cells``), or None.
        horizon: Steps the agent has left (the guard's rollouts stop there); default ``max_steps``.

    Example:
        An agent about to walk through red cells it doesn't know cost 15 each: ``decide(world, preds,
        belief, s, threshold=-20, signs=(-1,))`` speaks, with the cover "the red cells".
    """
    state = int(state)
    plan = world.rollout_in_truth(belief, state, max_steps)
    cross = crossing_step(plan.rewards, threshold)
    lowest = float(np.min(np.cumsum(plan.rewards))) if len(plan.rewards) else 0.0
    numbers: dict[str, Any] = {"plan_return": round(plan.total, 3), "plan_steps": len(plan.actions),
                               "threshold": threshold, "crossing_step": cross, "lowest": round(lowest, 3)}
    horizon = max_steps if horizon is None else int(horizon)
    before = world.expected_return(belief, state, horizon)
    numbers["before_return"] = round(before, 3)
    tried: list[dict[str, Any]] = []
    for sign in signs:
        result = spear(world, belief, state, predicates, predicates.costs, threshold=threshold, k=k, rng=rng,
                       max_steps=max_steps, sign=sign, retrain=retrain)
        if result.case == 0:
            continue
        tell = world.with_bad_states if sign < 0 else world.with_good_states

        def heard(update: Update) -> RewardBelief:
            return tell(belief, [s for s in update.states if s != state])  # the agent sees the state it is in

        updates = _distinct(_update(world, predicates, result, sign, st, coords) for st in FALLBACKS[style])
        update, checked = first_improving(updates, before, lambda u: world.expected_return(heard(u), state, horizon),
                                          lambda u: f"{SIGN_NAMES[sign]} {u.style}")
        tried += checked
        if update is None:
            continue
        after = world.rollout_in_truth(heard(update), state, max_steps)
        best = world.rollout_in_truth(world.true_belief, state, max_steps)
        numbers.update(result.numbers())
        numbers.update(sign=SIGN_NAMES[sign], style=update.style, overstatement=update.overstatement,
                       understatement=update.understatement, claimed=len(update.states),
                       after_return=round(after.total, 3), after_steps=len(after.actions),
                       best_return=round(best.total, 3), best_steps=len(best.actions),
                       risky_rollouts=sum(1 for r in result.rollouts if r <= threshold), guard=tried)
        reason = "no_cover" if update.no_cover else "spear_update"
        return SpearDecision(True, reason, sign, numbers, plan.states, result.targets, tuple(update.states), update)
    if tried:
        numbers["guard"] = tried
        return SpearDecision(False, "no_improvement", 0, numbers, plan.states)
    return SpearDecision(False, "plan_ok" if cross is None else "nothing_to_say", 0, numbers, plan.states)


def _distinct(updates):
    """The updates in order, each only once (C2 falls back to C1's cells when no exact cover exists); lazy,
    so a more literal update is only built when the guard turns the ones before it down."""
    seen: set[tuple] = set()
    for u in updates:
        if (u.style, u.states) not in seen:
            seen.add((u.style, u.states))
            yield u


def _update(world: BeliefWorld, predicates: PredicateSet, result: SpearResult, sign: int, style: str,
            coords) -> Update:
    """The update of ``result`` in ``style``. C2's don't-cares are the states of the same valence (other
    fires, other good cells: naming them is not a wrong claim); its path to keep off is O-bar for a
    negative update and the not-good states for a positive one, as in SPEAR-IP."""
    if style == "C1":
        return raw_update(result.targets, coords, templates=spear_templates())
    if sign < 0:
        dont_care, avoid = world.states_where(-1), result.desired[1:]
    else:
        dont_care = world.states_where(1)
        avoid = np.flatnonzero(world.true_valence <= 0)
    if style == "C2":
        return exact_update(predicates, result.targets, dont_care=dont_care.tolist(), avoid=list(avoid), coords=coords,
                            templates=spear_templates())
    return relaxed_update(predicates, result.targets, list(avoid), cover=result.cover, coords=coords,
                          templates=spear_templates())
