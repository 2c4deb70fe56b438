"""The evacuation coach's decision: speak a SPEAR update when the evacuee's plan crosses R_L.

Each turn the coach rolls the evacuee's believed plan forward in the true building (SPEAR's
Algorithm 2). If the running reward falls to the threshold R_L at a state whose reward the
evacuee has wrong (a fire they don't know of), SPEAR-IP finds the cheapest predicate cover of
those states that keeps off the path the evacuee should take instead, and the coach says it in one
of the three update styles of thesis 3.2.6.2. Every number behind the choice is recorded, so
"why?" and evaluations can be answered from the log.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from coachbot.explain.describe import Update, exact_update, raw_update, relaxed_update
from coachbot.explain.predicates import PredicateSet
from coachbot.explain.spear import SpearResult, spear
from coachbot.sim.evacuation.building import Cell
from coachbot.sim.evacuation.world import Belief, EvacuationWorld

#: Update style per coach condition (thesis 3.2.6.2): C3 relaxed cover, C2 exact cover, C1 raw states.
STYLES = {"coach": "C3", "baseline": "C3", "exact": "C2", "raw": "C1"}
#: Rollouts of Algorithm 2 in a stochastic building (the thesis used k = 10).
STOCHASTIC_ROLLOUTS = 10


@dataclass(frozen=True)
class Decision:
    """A speak-or-stay-silent decision with its reasons.

    Attributes:
        speak: Whether the coach speaks an update now.
        reason: ``spear_update``, ``no_cover`` (case 2: said with raw cells), ``plan_safe``,
            ``no_route`` or ``condition_silent``.
        numbers: The figures behind it: the plan's true return, R_L, SPEAR's case, cover cost,
            over- and understatement, the safe alternative.
        plan: The evacuee's believed plan as rolled out in the true building.
        targets: S-bar as cells (the fires the plan runs into).
        claimed: The cells the update says are on fire.
        update: The reward update to say, if any.
    """

    speak: bool
    reason: str
    numbers: dict[str, Any] = field(default_factory=dict)
    plan: tuple[Cell, ...] = ()
    targets: tuple[Cell, ...] = ()
    claimed: tuple[Cell, ...] = ()
    update: Update | None = None

    def to_data(self) -> dict[str, Any]:
        data: dict[str, Any] = {"speak": self.speak, "reason": self.reason, "numbers": dict(self.numbers)}
        if self.targets:
            data["targets"] = [list(c) for c in self.targets]
        if self.update is not None:
            data["update"] = {"style": self.update.style, "dnf": self.update.dnf,
                              "predicates": list(self.update.predicates)}
        return data


def decide(world: EvacuationWorld, predicates: PredicateSet, belief: Belief, position: Cell, *, style: str = "C3",
           rng: np.random.Generator | None = None) -> Decision:
    """Decide whether to speak to the evacuee at ``position`` holding ``belief`` (the coach's estimate).

    Args:
        world: The true building.
        predicates: The building's predicates (``building_predicates`` plus composites).
        belief: The coach's estimate of what the evacuee believes.
        position: Where the evacuee is.
        style: ``C3`` relaxed cover, ``C2`` exact cover or ``C1`` raw states.
        rng: Generator for Algorithm 2's sampled rollouts in a stochastic building.
    """
    b = world.building
    plan = world.rollout_in_truth(belief, position)
    cells = tuple(world.cell(s) for s in plan.states)
    fire_step = next((i for i, c in enumerate(cells) if world.is_fire(c)), None)
    numbers: dict[str, Any] = {"plan_return": round(plan.total, 3), "plan_steps": len(plan.actions),
                               "threshold": b.threshold, "fire_step": fire_step}
    stochastic = b.slip > 0 and rng is not None
    start = world.grid.state_of(position)
    result = spear(world, belief, start, predicates, predicates.costs, threshold=b.threshold,
                   k=STOCHASTIC_ROLLOUTS if stochastic else 1, rng=rng if stochastic else None,
                   max_steps=b.max_steps)
    numbers.update(result.numbers())
    numbers["risky_rollouts"] = sum(1 for r in result.rollouts if r <= b.threshold)
    if result.case == 0:
        escapes = plan.terminated and world.exit_at(cells[-1]) is not None
        return Decision(False, "plan_safe" if escapes else "no_route", numbers, cells)
    update = _update(world, predicates, result, style)
    claimed = tuple(world.cell(s) for s in update.states)
    after = world.rollout_in_truth(world.with_bad_states(belief, update.states), position)
    safe = world.rollout_in_truth(world.true_belief, position)
    safe_exit = world.exit_at(world.cell(safe.states[-1])) if safe.terminated else None
    numbers.update(style=update.style, overstatement=update.overstatement, understatement=update.understatement,
                   claimed=len(update.states), after_return=round(after.total, 3), safe_return=round(safe.total, 3),
                   safe_steps=len(safe.actions), safe_exit=safe_exit.id if safe_exit else None)
    reason = "no_cover" if update.no_cover else "spear_update"
    return Decision(True, reason, numbers, cells, tuple(world.cell(s) for s in result.targets), claimed, update)


def _update(world: EvacuationWorld, predicates: PredicateSet, result: SpearResult, style: str) -> Update:
    coords = world.grid.cells + 1  # cells are spoken from 1
    if style == "C1":
        return raw_update(result.targets, coords)
    if style == "C2":
        fires = [world.grid.state_of(c) for c in world.building.fires]
        return exact_update(predicates, result.targets, dont_care=fires, avoid=result.desired[1:], coords=coords)
    return relaxed_update(predicates, result.targets, result.desired[1:], cover=result.cover, coords=coords)
