"""The evacuation coach's decision: speak a SPEAR update when the evacuee's plan crosses R_L.

Each turn the coach rolls the evacuee's believed plan forward in the true building (SPEAR's
Algorithm 2). If the running reward falls to the threshold R_L at a state whose reward the
evacuee has wrong (a fire they don't know of), SPEAR-IP finds the cheapest predicate cover of
those states that keeps off the path the evacuee should take instead, and the coach says it in one
of the three update styles of thesis 3.2.6.2. When that path needs an exit the evacuee never found,
the update shows it too ("There's fire in the entryway; the back door is clear, head there.").

Nothing is said before it is checked (:mod:`coachbot.explain.guard`): each candidate update is
applied to the estimate of the evacuee's belief, the re-planned route is rolled out in the true
building, and the coach speaks the first candidate whose true return beats silence: the condition's
own style, then with the safe route's exit shown, then more literal styles (C2, then C1). When none
helps it stays silent and logs why. Every number behind the choice is recorded, so "why?" and
evaluations can be answered from the log.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from coachbot.dialogue.templates import spear_templates
from coachbot.explain.describe import Update, exact_update, raw_update, relaxed_update, update_text
from coachbot.explain.guard import FALLBACKS, first_improving
from coachbot.explain.predicates import PredicateSet
from coachbot.explain.spear import SpearResult, spear
from coachbot.sim.evacuation.building import Cell
from coachbot.sim.evacuation.world import Belief, EvacuationWorld

#: Update style per coach condition (thesis 3.2.6.2): C3 relaxed cover, C2 exact cover, C1 raw states.
STYLES = {"coach": "C3", "baseline": "C3", "exact": "C2", "raw": "C1"}
#: Rollouts of Algorithm 2 in a stochastic building (the thesis used k = 10).
STOCHASTIC_ROLLOUTS = 10
#: Re-planned rollouts when the guard looks for every fire the evacuee would run into in turn.
RETRAIN_ROLLOUTS = 8


@dataclass(frozen=True)
class Decision:
    """A speak-or-stay-silent decision with its reasons.

    Attributes:
        speak: Whether the coach speaks an update now.
        reason: ``spear_update``, ``no_cover`` (case 2: said with raw cells), ``show_exit`` (only an
            exit to show), ``plan_safe``, ``no_route``, ``no_improvement`` (no candidate update would
            make the evacuee's true return better than silence) or ``condition_silent``.
        numbers: The figures behind it: the plan's true return, R_L, SPEAR's case, cover cost,
            over- and understatement, the safe alternative, and the guard's ``before_return`` and
            each candidate it tried (``guard``).
        plan: The evacuee's believed plan as rolled out in the true building.
        targets: S-bar as cells (the fires the plan runs into).
        claimed: The cells the update says are on fire.
        update: The negative reward update to say (the fire), if any.
        reveal: The positive part: the exits to show, as an update over the exit predicates.
        exits: The ids of the exits ``reveal`` names.
    """

    speak: bool
    reason: str
    numbers: dict[str, Any] = field(default_factory=dict)
    plan: tuple[Cell, ...] = ()
    targets: tuple[Cell, ...] = ()
    claimed: tuple[Cell, ...] = ()
    update: Update | None = None
    reveal: Update | None = None
    exits: tuple[str, ...] = ()

    def to_data(self) -> dict[str, Any]:
        data: dict[str, Any] = {"speak": self.speak, "reason": self.reason, "numbers": dict(self.numbers)}
        if self.targets:
            data["targets"] = [list(c) for c in self.targets]
        if self.update is not None:
            data["update"] = {"style": self.update.style, "dnf": self.update.dnf,
                              "predicates": list(self.update.predicates)}
        if self.reveal is not None:
            data["reveal"] = {"style": self.reveal.style, "dnf": self.reveal.dnf, "exits": list(self.exits)}
        return data


@dataclass(frozen=True)
class Candidate:
    """One update the guard may speak: the fire to warn of and the exits to show (either may be None)."""

    style: str
    update: Update | None
    reveal: Update | None
    result: SpearResult
    whole: bool = False  # S-bar of re-planned rollouts: every fire they would run into in turn

    @property
    def label(self) -> str:
        return self.style + ("+exit" if self.reveal is not None else "") + (" (all fires)" if self.whole else "")


def decide(world: EvacuationWorld, predicates: PredicateSet, belief: Belief, position: Cell, *, style: str = "C3",
           rng: np.random.Generator | None = None, exits: PredicateSet | None = None,
           horizon: int | None = None) -> Decision:
    """Decide whether to speak to the evacuee at ``position`` holding ``belief`` (the coach's estimate).

    Args:
        world: The true building.
        predicates: The building's predicates (``building_predicates`` plus composites).
        belief: The coach's estimate of what the evacuee believes.
        position: Where the evacuee is.
        style: ``C3`` relaxed cover, ``C2`` exact cover or ``C1`` raw states.
        rng: Generator for Algorithm 2's sampled rollouts in a stochastic building.
        exits: The exit predicates (``exit_predicates``), the words for showing a way out; without
            them the coach only warns.
        horizon: Steps the evacuee has left (the guard's rollouts stop there); default the building's cap.
    """
    b = world.building
    horizon = b.dynamics.max_steps if horizon is None else int(horizon)
    plan = world.rollout_in_truth(belief, position)
    cells = tuple(world.cell(s) for s in plan.states)
    fire_step = next((i for i, c in enumerate(cells) if world.is_fire(c)), None)
    numbers: dict[str, Any] = {"plan_return": round(plan.total, 3), "plan_steps": len(plan.actions),
                               "threshold": b.coach.threshold, "fire_step": fire_step}
    stochastic = b.dynamics.slip > 0 and rng is not None
    start = world.grid.state_of(position)
    result = spear(world, belief, start, predicates, predicates.costs, threshold=b.coach.threshold,
                   k=STOCHASTIC_ROLLOUTS if stochastic else 1, rng=rng if stochastic else None,
                   max_steps=b.dynamics.max_steps, reveal=exits is not None)
    numbers.update(result.numbers())
    numbers["risky_rollouts"] = sum(1 for r in result.rollouts if r <= b.coach.threshold)
    if not result.speaks:
        escapes = plan.terminated and world.exit_at(cells[-1]) is not None
        return Decision(False, "plan_safe" if escapes else "no_route", numbers, cells)
    targets = tuple(world.cell(s) for s in result.targets)
    safe = world.rollout_in_truth(world.true_belief, position)
    safe_exit = world.exit_at(world.cell(safe.states[-1])) if safe.terminated else None
    before = world.expected_return(belief, position, horizon)
    numbers.update(safe_return=round(safe.total, 3), safe_steps=len(safe.actions),
                   safe_exit=safe_exit.id if safe_exit else None, before_return=round(before, 3))

    def heard(c: Candidate) -> Belief:  # as the session tells it: they can see their own cell is not burning
        told = belief.with_fires(world.cell(s) for s in (c.update.states if c.update else ()) if s != start)
        return world.with_good_states(told, c.reveal.states) if c.reveal is not None else told

    shown = [world.grid.state_of(safe_exit.cell)] if safe_exit and safe_exit.id not in belief.exits else []

    def escapes(c: Candidate) -> bool:
        return world.is_goal(world.rollout_in_truth(heard(c), position).states[-1])

    def full() -> SpearResult | None:
        """S-bar over re-planned rollouts: told of the first fire, would they run into the next?"""
        if not result.targets:
            return None
        return spear(world, belief, start, predicates, predicates.costs, threshold=b.coach.threshold,
                     k=RETRAIN_ROLLOUTS, rng=rng if stochastic else None, max_steps=b.dynamics.max_steps,
                     reveal=exits is not None, retrain=True)

    def options():  # lazy: S-bar over re-planned rollouts is found only if the first candidates fail
        seen: set[tuple] = set()
        whole: SpearResult | None = None
        for i, st in enumerate(FALLBACKS[style]):
            yield from _candidates(world, predicates, exits, result, st, shown, seen)
            if i == 0:
                whole = full()
            if whole is not None and len(whole.targets) > len(result.targets):
                yield from _candidates(world, predicates, exits, whole, st, shown, seen, whole=True)

    chosen, tried = first_improving(options(), before, lambda c: world.expected_return(heard(c), position, horizon),
                                    lambda c: c.label, escapes)
    numbers["guard"] = tried
    if chosen is None:
        return Decision(False, "no_improvement", numbers, cells, targets)
    if chosen.whole:  # the figures of the S-bar it said
        numbers.update(chosen.result.numbers())
        targets = tuple(world.cell(s) for s in chosen.result.targets)
    after_belief = heard(chosen)
    after = world.rollout_in_truth(after_belief, position)
    update, reveal = chosen.update, chosen.reveal
    numbers.update(style=(update or reveal).style, said=chosen.label,
                   overstatement=update.overstatement if update else 0,
                   understatement=update.understatement if update else 0,
                   claimed=len(update.states) if update else 0,
                   after_return=round(after.total, 3), after_steps=len(after.actions),
                   after_escapes=world.is_goal(after.states[-1]),
                   shown_exits=sorted(after_belief.exits - belief.exits),
                   exit_needed=reveal is not None and tuple(reveal.states) == tuple(chosen.result.revealed))
    claimed = tuple(world.cell(s) for s in update.states) if update else ()
    if update is None:
        reason = "show_exit"
    else:
        reason = "no_cover" if update.no_cover else "spear_update"
    return Decision(True, reason, numbers, cells, targets, claimed, update, reveal,
                    tuple(sorted(after_belief.exits - belief.exits)))


def _candidates(world: EvacuationWorld, predicates: PredicateSet, exits: PredicateSet | None, result: SpearResult,
                style: str, shown: list[int], seen: set[tuple], *, whole: bool = False) -> list[Candidate]:
    """The guard's candidates in ``style``: the update with the exits SPEAR found missing, then with the safe
    route's exit (``shown``) if that is another. Candidates claiming what one in ``seen`` claims are left out."""
    reveals = [tuple(result.revealed)] if result.revealed or result.targets else []
    if exits is not None and shown and tuple(shown) not in reveals:
        reveals.append(tuple(shown))
    update = _update(world, predicates, result, style) if result.targets else None
    out: list[Candidate] = []
    for states in reveals:
        reveal = _reveal(world, exits, states, style) if states else None
        key = (update.states if update else (), update.style if update else "", states)
        if key in seen or (update is None and reveal is None):
            continue
        seen.add(key)
        out.append(Candidate(style, update, reveal, result, whole))
    return out


def _update(world: EvacuationWorld, predicates: PredicateSet, result: SpearResult, style: str) -> Update:
    coords = world.grid.cells + 1  # cells are spoken from 1
    if style == "C1":
        return raw_update(result.targets, coords, templates=spear_templates())
    if style == "C2":
        fires = [world.grid.state_of(c) for c in world.building.fires]
        return exact_update(predicates, result.targets, dont_care=fires, avoid=result.desired[1:], coords=coords,
                            templates=spear_templates())
    return relaxed_update(predicates, result.targets, result.desired[1:], cover=result.cover, coords=coords,
                          templates=spear_templates())


def _reveal(world: EvacuationWorld, exits: PredicateSet | None, states, style: str) -> Update:
    """The positive part: the exits at ``states`` in ``style`` (C1 their cells, else their names)."""
    if style == "C1" or exits is None:
        return raw_update(states, world.grid.cells + 1, templates=spear_templates())
    return relaxed_update(exits, states, [s for s in range(world.mdp.n_states) if not world.is_goal(s)],
                          templates=spear_templates())


def utterance(decision: Decision, templates, rng: np.random.Generator, *, baseline: bool = False):
    """What the coach says for a speaking ``decision``: the fire, the way out, or both in one line."""
    from coachbot.dialogue.templates import Utterance

    update, reveal = decision.update, decision.reveal
    if reveal is None:
        assert update is not None
        return update_text(update, templates, rng, baseline=baseline)
    raw = reveal.style == "C1"
    if update is None:
        key = ("spear_baseline_raw_positive" if baseline else "spear_raw_exit") if raw else \
              ("spear_baseline_positive" if baseline else "spear_exit")
        return update_text(reveal, templates, rng, baseline=baseline, negative=False, key=key)
    if not raw and not update.no_cover and update.style != "C1":
        key = "spear_baseline_exit" if baseline else "spear_negative_exit"
        return update_text(update, templates, rng, baseline=baseline, key=key, exit=reveal.dnf)
    first = update_text(update, templates, rng, baseline=baseline)
    then = templates.render("spear_baseline_raw_exit_then" if baseline else "spear_raw_exit", rng,
                            cells=reveal.dnf) if raw else \
        templates.render("spear_baseline_exit_then" if baseline else "spear_exit_then", rng, exit=reveal.dnf)
    return Utterance(f"{first.text} {then.text}", f"{first.template}+{then.template}")
