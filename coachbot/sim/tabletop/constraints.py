"""What each constraint function means to the planner: a test over many poses of the held cup at once.

PARSEC only names constraints; the planner needs their meaning. Every thing in the world has a
centre, a footprint seen from above, a bottom and a top height, and a tilt (0 except for the
held cup, whose pose varies):

- ``upright(a)``: a's tilt is at most the world's upright tolerance;
- ``max_tilt(a, angle)``: a's tilt is at most ``angle`` degrees;
- ``above(a, b)``: a's centre is over b's footprint and a's bottom is at or above b's top;
- ``below(a, b)``: a's centre is over b's footprint and a's top is at or below b's bottom;
- ``min_distance(a, h, d)``: a's centre is at least ``d`` cm from h's, seen from above.

Example:
    >>> import numpy as np
    >>> from coachbot.sim.tabletop.domain import Thing, World
    >>> w = World(100, 80, 10, (0, 10), (0, 90), 45, 15, "cup", 10, 4,
    ...           {"cup": Thing("cup", "held"), "bowl": Thing("bowl", "disc", (50, 40), radius=8, height=10)})
    >>> poses = np.array([[50, 40, 10, 0], [50, 40, 0, 0], [20, 40, 10, 90]], float)
    >>> holds(Constraint("above", ("cup", "bowl")), w, poses).tolist()
    [True, False, False]
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from coachbot.parsec.vocabulary import Constraint, ParamType

#: Constraint function -> argument kinds: a thing (object or person), or a lifted unit.
SEMANTICS: dict[str, tuple[str, ...]] = {
    "upright": ("thing",),
    "above": ("thing", "thing"),
    "below": ("thing", "thing"),
    "min_distance": ("thing", "thing", "cm"),
    "max_tilt": ("thing", "degrees"),
}

#: A seated person's footprint radius and height (cm), for ``above``/``below`` a person.
PERSON_RADIUS, PERSON_HEIGHT = 20.0, 130.0


def check_signature(name: str, types: list[ParamType]) -> str | None:
    """Why ``name(types...)`` does not fit the planner's meaning of ``name``, or None."""
    kinds = SEMANTICS[name]
    if len(types) != len(kinds):
        return f"the planner's {name} takes {len(kinds)} arguments ({', '.join(kinds)}), not {len(types)}"
    for t, kind in zip(types, kinds):
        if kind == "thing" and t.lifted:
            return f"{name} needs an object or person where the lifted type {t.name!r} is"
        if kind != "thing" and (not t.lifted or t.unit != kind):
            return f"{name} needs a lifted type with unit {kind!r} where {t.name!r} is"
    return None


@dataclass(frozen=True)
class _Shape:
    cx: np.ndarray
    cy: np.ndarray
    bottom: np.ndarray
    top: np.ndarray
    tilt: np.ndarray
    radius: float | np.ndarray | None  # a disc footprint, or None for a rectangle
    half: tuple[float, float] = (0.0, 0.0)


def _shape(world, name: str, poses: np.ndarray) -> _Shape:
    n = len(poses)
    full = lambda v: np.full(n, float(v))  # noqa: E731
    if name == world.held:
        x, y, z, t = poses.T
        return _Shape(x, y, z, z + world.cup_height, t, world.cup_radius)
    thing = world.things[name]
    zero = full(0.0)
    if thing.kind == "person":
        return _Shape(full(thing.at[0]), full(thing.at[1]), zero, full(PERSON_HEIGHT), zero, PERSON_RADIUS)
    if thing.kind == "disc":
        return _Shape(full(thing.at[0]), full(thing.at[1]), zero, full(thing.height), zero, thing.radius)
    return _Shape(full(thing.at[0]), full(thing.at[1]), zero, full(thing.height), zero, None,
                  (thing.size[0] / 2, thing.size[1] / 2))


def _over(a: _Shape, b: _Shape) -> np.ndarray:
    if b.radius is not None:
        return np.hypot(a.cx - b.cx, a.cy - b.cy) <= b.radius
    return (np.abs(a.cx - b.cx) <= b.half[0]) & (np.abs(a.cy - b.cy) <= b.half[1])


def holds(constraint: Constraint, world, poses: np.ndarray) -> np.ndarray:
    """Whether ``constraint`` holds at each pose (rows ``[x, y, z, tilt]`` of the held cup)."""
    name, args = constraint.function, constraint.args
    things = [_shape(world, a, poses) for a, kind in zip(args, SEMANTICS[name]) if kind == "thing"]
    if name == "upright":
        return things[0].tilt <= world.upright_tolerance
    if name == "max_tilt":
        return things[0].tilt <= _number(constraint, 1)
    if name == "above":
        return _over(things[0], things[1]) & (things[0].bottom >= things[1].top)
    if name == "below":
        return _over(things[0], things[1]) & (things[0].top <= things[1].bottom)
    if name == "min_distance":
        a, h = things
        return np.hypot(a.cx - h.cx, a.cy - h.cy) >= _number(constraint, 2)
    raise KeyError(f"no planner meaning for constraint {name!r}")


def _number(constraint: Constraint, position: int) -> float:
    n = constraint.number(position)
    if n is None:
        raise ValueError(f"{constraint.signature} needs a number for argument {position + 1}")
    return n


def over_what(world, poses: np.ndarray) -> list[str]:
    """For each pose, the name of the highest thing under the held cup's centre (the table at least)."""
    cup = _shape(world, world.held, poses)
    found = np.full(len(poses), "", dtype=object)
    best = np.full(len(poses), -1.0)
    for name, thing in world.things.items():
        if name == world.held or thing.kind == "person":
            continue
        shape = _shape(world, name, poses)
        hit = _over(cup, shape) & (shape.top > best)
        found[hit] = name
        best[hit] = shape.top[hit]
    return [str(f) for f in found]
