"""The evacuation coach's decision: speak when the evacuee's believed plan walks into danger.

This is the check at the heart of Algorithm 2 (thesis 3.2.4.4): roll the evacuee's plan forward
in the true building, accumulating the true reward, and flag the first state where the running
reward drops to the threshold R_L, or where the plan enters a fire. The coach then warns about
the region around that fire. SPEAR (its own module) replaces the region with a minimal predicate
cover; this module decides *when*, and records every number behind the choice.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from coachbot.sim.evacuation.building import Cell, Region
from coachbot.sim.evacuation.world import Belief, EvacuationWorld


@dataclass(frozen=True)
class Decision:
    """A speak-or-stay-silent decision with its reasons.

    Attributes:
        speak: Whether the coach warns now.
        reason: ``plan_enters_fire``, ``plan_safe``, ``already_warned``, ``no_route`` or ``finished``.
        numbers: The figures behind it (plan return, threshold, crossing step, safe alternative).
        plan: The cells of the evacuee's believed plan as rolled out in the true building.
        fire: The fire cell the plan enters, if any.
        region: The region of that fire, if it has one.
    """

    speak: bool
    reason: str
    numbers: dict[str, Any] = field(default_factory=dict)
    plan: tuple[Cell, ...] = ()
    fire: Cell | None = None
    region: Region | None = None

    def to_data(self) -> dict[str, Any]:
        data: dict[str, Any] = {"speak": self.speak, "reason": self.reason, "numbers": dict(self.numbers)}
        if self.fire is not None:
            data["fire"] = list(self.fire)
        if self.region is not None:
            data["region"] = self.region.id
        return data


def decide(world: EvacuationWorld, belief: Belief, position: Cell, warned: frozenset[str]) -> Decision:
    """Decide whether to warn the evacuee at ``position`` holding ``belief``.

    Args:
        world: The true building.
        belief: The coach's estimate of the evacuee's belief.
        position: Where the evacuee is.
        warned: Ids of regions (or ``"r,c"`` of fire cells) already warned about.
    """
    threshold = world.building.threshold
    plan = world.rollout_in_truth(belief, position)
    cells = tuple(world.cell(s) for s in plan.states)
    running = plan.cumulative()
    crossing = next((i + 1 for i, r in enumerate(running) if r <= threshold), None)
    numbers: dict[str, Any] = {
        "plan_return": round(plan.total, 3),
        "plan_steps": len(plan.actions),
        "threshold": threshold,
        "crossing_step": crossing,
    }
    end = cells[-1]
    if not world.is_fire(end):
        return Decision(False, "plan_safe" if plan.terminated else "no_route", numbers, cells)
    safe = world.rollout_in_truth(world.true_belief, position)
    safe_exit = world.exit_at(world.cell(safe.states[-1])) if safe.terminated else None
    numbers.update(
        fire_step=len(plan.actions),
        safe_return=round(safe.total, 3),
        safe_steps=len(safe.actions),
        safe_exit=safe_exit.id if safe_exit else None,
    )
    region = world.building.region_of(end)
    key = region.id if region else f"{end[0]},{end[1]}"
    if key in warned:
        return Decision(False, "already_warned", numbers, cells, end, region)
    return Decision(True, "plan_enters_fire", numbers, cells, end, region)


@dataclass(frozen=True)
class Warning:
    """What a warning will tell the evacuee, chosen so that it actually helps.

    Attributes:
        cells: The cells the evacuee will believe are on fire.
        precise: False when the whole region is named ("keep out of the kitchen"), True when only
            the burning cells of it are pointed out.
        plan_return: The true return of the evacuee's plan after hearing it.
    """

    cells: frozenset[Cell]
    precise: bool
    plan_return: float


def choose_warning(world: EvacuationWorld, belief: Belief, decision: Decision, position: Cell) -> Warning:
    """Pick the warning to give for ``decision``: the whole region if that gets the evacuee out, else the fires.

    Naming a region is short but imprecise: the evacuee then avoids all of it, as in the thesis's
    Fig. 3.10b. If avoiding all of it leaves no way to an exit the evacuee knows, the vague warning
    would trap them, so the coach points out only the burning cells of the region instead (the
    same idea as SPEAR's case 3: language that blocks the desired path must be refined). The
    evacuee's own cell is never included: they can see it is not burning.
    """
    fire = decision.fire
    assert fire is not None, "only warn about a plan that enters a fire"
    fires_in_region = ({c for c in decision.region.cells if world.is_fire(c)} if decision.region else {fire})
    options = [(set(decision.region.cells), False)] if decision.region is not None else []
    options.append((fires_in_region, True))
    best: Warning | None = None
    for cells, precise in options:
        cells = frozenset(cells - {position})
        plan = world.rollout_in_truth(belief.with_fires(cells), position)
        escapes = plan.terminated and world.exit_at(world.cell(plan.states[-1])) is not None
        candidate = Warning(cells, precise, round(plan.total, 3))
        if escapes:
            return candidate
        if best is None or candidate.plan_return > best.plan_return:
            best = candidate
    assert best is not None
    return best
