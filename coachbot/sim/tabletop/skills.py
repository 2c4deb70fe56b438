"""Running a tabletop skill and detecting its failure: the Boolean signal PARSEC starts from.

:class:`TabletopTask` plans the domain's skill under constraints and executes the plan (the
simulation is deterministic, so executing is following the poses), then applies the skill's
checks in order of time:

- ``spill``: the cup tips past the spill angle (handoff): ``spilled``;
- ``pour_into``: the cup pours (tips past the spill angle) anywhere but above the target
  object: ``missed`` (``no_pour`` if it never pours);
- ``comfort_of``: the cup comes closer to the person than they tolerate: ``too_close``.

Results are cached by constraint set, since evaluations replan the same few sets many times.

:meth:`TabletopTask.useless` is what the robot can tell about a constraint without asking anyone:
whether adding it could change what it does. A constraint the current plan already keeps leaves
that plan the cheapest one (the planner returns it again, and the skill fails again), and one
under which no plan exists cannot repair anything; a lifted one is tried over its type's range.
PARSEC asks about such constraints after equally scored ones that could change the motion
(see :mod:`coachbot.parsec.search`); nothing is removed from its tree.

Example::

    task = TabletopTask(load_tabletop("domains/tabletop/cleaning.toml"))
    task.check(()).failure.kind       # 'too_close'
"""

from __future__ import annotations

from dataclasses import dataclass, field
from itertools import product

import numpy as np

from coachbot.parsec.vocabulary import Constraint
from coachbot.sim.tabletop.constraints import holds, over_what
from coachbot.sim.tabletop.domain import Pose, TabletopDomain
from coachbot.sim.tabletop.planner import Planner


@dataclass(frozen=True)
class Failure:
    """What went wrong, at which step of the path, with the numbers the coach can quote."""

    kind: str
    step: int
    numbers: dict = field(default_factory=dict)


@dataclass(frozen=True)
class Outcome:
    """A planned and executed skill.

    Attributes:
        planned: A plan exists under the constraints (else nothing was executed).
        success: It was executed and no check failed.
        poses: The executed path.
        distances: Per pose, the horizontal distance from the cup to the nearest person (cm).
        failure: The first failure in time, if any.
    """

    planned: bool
    success: bool
    poses: tuple[Pose, ...] = ()
    distances: tuple[float, ...] = ()
    failure: Failure | None = None

    def to_data(self) -> dict:
        f = self.failure
        return {"planned": self.planned, "success": self.success, "steps": len(self.poses),
                "path": [[round(v, 3) for v in p] for p in self.poses],
                "failure": None if f is None else {"kind": f.kind, "step": f.step, "numbers": f.numbers}}


class TabletopTask:
    """A domain's skill: plan, execute, detect failure (``check`` is PARSEC's Planner.plan)."""

    def __init__(self, domain: TabletopDomain):
        self.domain = domain
        self.planner = Planner(domain)
        self._cache: dict[tuple[Constraint, ...], Outcome] = {}
        self._useless: dict[tuple, frozenset[str]] = {}

    def check(self, constraints: tuple[Constraint, ...]) -> Outcome:
        key = tuple(constraints)
        got = self._cache.get(key)
        if got is None:
            got = self._run(key)
            self._cache[key] = got
        return got

    def useless(self, constraints: tuple[Constraint, ...], candidates: tuple[Constraint, ...]) -> frozenset[str]:
        """Signatures of the ``candidates`` that cannot change the plan under ``constraints``.

        A candidate is useful when, for some grounding of its lifted arguments (a grid over each
        type's range), the current plan breaks it and a plan under it still exists. A lifted
        candidate already among ``constraints`` (with a number) is tried in its place, since a
        new number replaces the old one. Nothing is set aside when no plan exists to compare with.
        """
        key = (tuple(constraints), tuple(sorted(c.signature for c in candidates)))
        got = self._useless.get(key)
        if got is None:
            current = self.planner.plan(tuple(constraints))
            got = frozenset() if not current.found else frozenset(
                c.signature for c in candidates if not self._changes(tuple(constraints), current.states, c))
            self._useless[key] = got
        return got

    def _changes(self, constraints: tuple[Constraint, ...], current: tuple[int, ...], candidate: Constraint) -> bool:
        base = tuple(c for c in constraints if c.signature != candidate.signature)
        replacing = len(base) != len(constraints)
        for grounded in self._groundings(candidate):
            trial = base + (grounded,)
            if not replacing and self.planner.allowed(trial)[np.asarray(current)].all():
                continue  # the current plan keeps it: the planner would return that plan again
            plan = self.planner.plan(trial)
            if plan.found and plan.states != current:
                return True
        return False

    def _groundings(self, candidate: Constraint, steps: int = 16):
        """``candidate`` with every combination of grid numbers for its lifted arguments."""
        vocab = self.domain.vocabulary
        lifted = [(i, vocab.type(vocab.value(a).type)) for i, a in enumerate(candidate.args) if vocab.value(a).lifted]
        grids = [np.linspace(t.minimum if t.minimum is not None else 0.0,
                             t.maximum if t.maximum is not None else 100.0, steps) for _, t in lifted]
        for numbers in product(*grids):
            out = Constraint(candidate.function, candidate.args)
            for (i, _), n in zip(lifted, numbers):
                out = out.grounded(i, float(n))
            yield out

    def _run(self, constraints: tuple[Constraint, ...]) -> Outcome:
        plan = self.planner.plan(constraints)
        if not plan.found:
            return Outcome(False, False)
        poses = np.array(plan.poses)
        w, skill = self.domain.world, self.domain.skill
        people = [t for t in w.things.values() if t.kind == "person"]
        dist = (np.min([np.hypot(poses[:, 0] - p.at[0], poses[:, 1] - p.at[1]) for p in people], axis=0)
                if people else np.full(len(poses), np.inf))
        failures: list[Failure] = []
        tipped = poses[:, 3] > w.spill_angle
        if skill.spill and tipped.any():
            i = int(np.argmax(tipped))
            failures.append(Failure("spilled", i, {"tilt": round(float(poses[i, 3]), 3),
                                                   "spill_angle": w.spill_angle}))
        if skill.pour_into is not None:
            if not tipped.any():
                failures.append(Failure("no_pour", len(poses) - 1, {}))
            else:
                into = holds(Constraint("above", (w.held, skill.pour_into)), w, poses)
                missed = tipped & ~into
                if missed.any():
                    i = int(np.argmax(missed))
                    target = w.things[skill.pour_into].at
                    failures.append(Failure("missed", i, {
                        "onto": over_what(w, poses[i:i + 1])[0] or "floor",
                        "distance": round(float(np.hypot(poses[i, 0] - target[0], poses[i, 1] - target[1])), 3)}))
        if skill.comfort_of is not None:
            person = w.things[skill.comfort_of]
            d = np.hypot(poses[:, 0] - person.at[0], poses[:, 1] - person.at[1])
            i = int(np.argmin(d))
            if d[i] < (person.comfort or 0.0):
                failures.append(Failure("too_close", i, {"distance": round(float(d[i]), 3),
                                                         "person": skill.comfort_of}))
        failure = min(failures, key=lambda f: f.step) if failures else None
        return Outcome(True, failure is None, plan.poses, tuple(round(float(x), 3) for x in dist), failure)
