"""Tabletop task files (``domains/tabletop/*.toml``): the world, the skill, PARSEC's vocabulary.

The format is documented at the top of ``domains/tabletop/handoff.toml``. :func:`parse_tabletop`
validates everything and raises :class:`~coachbot.errors.DomainError` naming the file, the line,
the dotted key and what was expected; unknown keys are errors, so typos fail loudly.

Coordinates are centimetres on the table top seen from above: ``x`` left to right as the robot
faces the table, ``y`` away from the robot; ``z`` is the held cup's bottom above the table and
``tilt`` its tilt in degrees (0 upright).
"""

from __future__ import annotations

import difflib
import math
import re
import tomllib
from dataclasses import dataclass
from pathlib import Path

from coachbot.errors import DomainError, load_input
from coachbot.parsec.language import LanguageSettings
from coachbot.parsec.vocabulary import Constraint, Entry, Function, ParamType, Value, Vocabulary, parse_call
from coachbot.sim.domain_text import DomainText, key_line, key_lines
from coachbot.sim.tabletop.constraints import SEMANTICS, check_signature

SCENARIO_ID = "tabletop"
TASKS = ("handoff", "pouring", "cleaning")
Pose = tuple[float, float, float, float]  # x, y, z (cm), tilt (degrees)


@dataclass(frozen=True)
class Thing:
    """Something on or at the table. ``kind``: ``held`` (the cup), ``surface`` (the table), ``disc``,
    ``box`` or ``person``. ``comfort`` is how close a person tolerates the cup (hidden from PARSEC);
    ``was_at`` is where an object stood when the skill was trained (drawn as a ghost)."""

    name: str
    kind: str
    at: tuple[float, float] = (0.0, 0.0)
    radius: float = 0.0
    size: tuple[float, float] = (0.0, 0.0)
    height: float = 0.0
    comfort: float | None = None
    was_at: tuple[float, float] | None = None


@dataclass(frozen=True)
class World:
    width: float
    depth: float
    cell: float
    heights: tuple[float, ...]
    tilts: tuple[float, ...]
    spill_angle: float
    upright_tolerance: float
    held: str
    cup_height: float
    cup_radius: float
    things: dict[str, Thing]


@dataclass(frozen=True)
class Goal:
    """Where the skill ends: every given bound must hold."""

    near: str | None = None
    within: float | None = None
    at: tuple[float, float] | None = None
    min_height: float | None = None
    max_height: float | None = None
    min_tilt: float | None = None
    max_tilt: float | None = None


@dataclass(frozen=True)
class Skill:
    """The trained skill: start, demonstration keyframes, goal, and the failure checks.

    Attributes:
        constrain_while: ``always``, or ``pouring`` (PARSEC's constraints hold only while the cup
            is tipped past the spill angle: "keep the cup above the bowl while pouring").
        spill: Failure if the cup ever tips past the spill angle.
        pour_into: Failure if the cup pours anywhere but above this object.
        comfort_of: Failure if the cup comes closer to this person than they tolerate.
    """

    start: Pose
    demonstration: tuple[Pose, ...]
    demo_weight: float
    tilt_weight: float
    constrain_while: str
    goal: Goal
    spill: bool
    pour_into: str | None
    comfort_of: str | None


@dataclass(frozen=True)
class TabletopDomain(DomainText):
    """A validated task file.

    Attributes (beyond the file's, :class:`~coachbot.sim.domain_text.DomainText`):
        task: The task's name (``[scenario] task``, e.g. ``pouring``).
        target: The constraint that repairs the skill, or None when the vocabulary cannot express
            ``target_text`` (PARSEC then runs out of questions, as it should).
        explanation: What the simulated person says went wrong (demo and evaluation default).
        values: What the simulated person says for each lifted argument position of the target.
    """

    task: str
    world: World
    skill: Skill
    vocabulary: Vocabulary
    language: LanguageSettings
    epsilon: float
    target_text: str
    target: Constraint | None
    explanation: str
    values: dict[int, str]
    max_rounds: int


def _range(low: float | None, high: float | None) -> str:
    """``at least 0``, ``at most 1``, ``in [0, 1]``: the allowed range in words."""
    if high is None:
        return f"at least {low:g}"
    if low is None:
        return f"at most {high:g}"
    return f"in [{low:g}, {high:g}]"


class _Check:
    """Raises DomainErrors that point into one file."""

    def __init__(self, text: str, path: str):
        self.path, self.keys = path, key_lines(text)

    def line(self, key: str) -> int | None:
        return key_line(self.keys, key)

    def fail(self, key: str, message: str):
        raise DomainError(self.path, message, line=self.line(key), key=key)

    def table(self, data: dict, key: str, allowed: tuple[str, ...] | None, required: bool = True) -> dict:
        name = key.rsplit(".", 1)[-1]
        if name not in data:
            if required:
                self.fail(key, f"missing section [{key}]")
            return {}
        t = data[name]
        if not isinstance(t, dict):
            self.fail(key, f"[{key}] must be a table, got {t!r}")
        if allowed is not None:
            for k in t:
                if k not in allowed:
                    hint = difflib.get_close_matches(k, allowed, n=1)
                    self.fail(f"{key}.{k}", f"unknown key {k!r} in [{key}]" + (f" (did you mean {hint[0]!r}?)" if hint
                              else "") + f"; expected one of: {', '.join(allowed)}")
        return t

    def number(self, t: dict, key: str, default: float | None = None, low: float | None = None,
               high: float | None = None, required: bool = True) -> float | None:
        name = key.rsplit(".", 1)[-1]
        if name not in t:
            if required and default is None:
                self.fail(key, f"missing key {name!r}; expected a number")
            return default
        v = t[name]
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            self.fail(key, f"{key} must be a finite number, got {v!r}")
        if (low is not None and v < low) or (high is not None and v > high):
            self.fail(key, f"{key} must be {_range(low, high)}, got {v!r}")
        return float(v)

    def string(self, t: dict, key: str, default: str | None = None, choices: tuple[str, ...] | None = None) -> str:
        name = key.rsplit(".", 1)[-1]
        if name not in t:
            if default is None:
                self.fail(key, f"missing key {name!r}; expected a string")
            return default
        v = t[name]
        if not isinstance(v, str) or (default is None and not v.strip()):
            self.fail(key, f"{key} must be a non-empty string, got {v!r}")
        if choices is not None and v not in choices:
            self.fail(key, f"{key} must be one of {', '.join(choices)}, got {v!r}")
        return v

    def numbers(self, t: dict, key: str, length: int | None = None, required: bool = True) -> tuple[float, ...] | None:
        name = key.rsplit(".", 1)[-1]
        if name not in t:
            if required:
                self.fail(key, f"missing key {name!r}; expected an array of numbers")
            return None
        v = t[name]
        if not isinstance(v, list) or not v or not all(isinstance(x, (int, float)) and not isinstance(x, bool)
                                                       for x in v) or (length is not None and len(v) != length):
            want = f"{length} numbers" if length else "a non-empty array of numbers"
            self.fail(key, f"{key} must be {want}, got {v!r}")
        return tuple(float(x) for x in v)

    def words(self, t: dict, key: str) -> tuple[str, ...]:
        name = key.rsplit(".", 1)[-1]
        v = t.get(name, [])
        if not isinstance(v, list) or not all(isinstance(x, str) and x.strip() for x in v):
            self.fail(key, f"{key} must be an array of words, got {v!r}")
        return tuple(x.strip().lower() for x in v)


def parse_tabletop(text: str, path: str = "<string>") -> TabletopDomain:
    """Parse and validate a tabletop task file (see the module docstring)."""
    ck = _Check(text, path)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:  # Python 3.11's error has no lineno, only "(at line N, ...)"
        m = re.search(r"at line (\d+)", str(exc))
        raise DomainError(path, f"not valid TOML: {exc}", line=int(m.group(1)) if m else None) from exc
    for k in data:
        if k not in ("scenario", "world", "skill", "vocabulary", "language", "task"):
            ck.fail(k, f"unknown section [{k}]; expected scenario, world, skill, vocabulary, language, task")
    sc = ck.table(data, "scenario", ("id", "task", "name", "description"))
    if sc.get("id") != SCENARIO_ID:
        ck.fail("scenario.id", f"scenario.id must be {SCENARIO_ID!r}, got {sc.get('id')!r}")
    task = ck.string(sc, "scenario.task")
    name = ck.string(sc, "scenario.name")
    description = ck.string(sc, "scenario.description", default="")
    vocab = _vocabulary(ck, ck.table(data, "vocabulary", ("functions", "types", "values", "function_words")))
    world = _world(ck, ck.table(data, "world", ("width", "depth", "cell", "heights", "tilts", "spill_angle",
                                                "upright_tolerance", "held", "cup_height", "cup_radius", "objects",
                                                "humans")), vocab)
    skill = _skill(ck, ck.table(data, "skill", ("start", "demonstration", "demo_weight", "tilt_weight",
                                                "constrain_while", "goal", "checks")), world)
    lang = ck.table(data, "language", ("similarity_floor", "epsilon", "ignore", "exact_claims"), required=False)
    claims = lang.get("exact_claims", True)
    if not isinstance(claims, bool):
        ck.fail("language.exact_claims", f"language.exact_claims must be true or false, got {claims!r}")
    settings = LanguageSettings(ck.number(lang, "language.similarity_floor", 0.8, 0.0, 1.0),
                                frozenset(ck.words(lang, "language.ignore")), claims)
    epsilon = ck.number(lang, "language.epsilon", 0.01, 1e-9, 0.5)
    tk = ck.table(data, "task", ("target", "explanation", "values", "max_rounds"))
    target_text = ck.string(tk, "task.target")
    target = _target(ck, target_text, vocab)
    values: dict[int, str] = {}
    raw = tk.get("values", {})
    if not isinstance(raw, dict):
        ck.fail("task.values", f"task.values must be a table of argument name = \"text\", got {raw!r}")
    for arg, said in raw.items():
        if target is None or arg not in target.args or not vocab.value(arg).lifted:
            ck.fail(f"task.values.{arg}", f"{arg!r} is not a lifted argument of the target {target_text!r}")
        if not isinstance(said, str) or not said.strip():
            ck.fail(f"task.values.{arg}", f"expected what the person says, e.g. \"40 cm\", got {said!r}")
        values[target.args.index(arg)] = said
    if target is not None:
        for i, a in enumerate(target.args):
            if vocab.value(a).lifted and i not in values:
                ck.fail("task.values", f"the target {target_text!r} has the lifted argument {a!r}: give "
                        f"[task.values] {a} = \"...\", what the person says when asked")
    max_rounds = int(ck.number(tk, "task.max_rounds", 4, 1, 20))
    return TabletopDomain(path=path, source=text, name=name, description=description, task=task, world=world,
                          skill=skill, vocabulary=vocab, language=settings, epsilon=epsilon, target_text=target_text,
                          target=target, explanation=ck.string(tk, "task.explanation"), values=values,
                          max_rounds=max_rounds)


def _entry(ck: _Check, t: dict, key: str) -> Entry:
    return Entry(ck.words(t, f"{key}.exact"), ck.words(t, f"{key}.similar"))


def _vocabulary(ck: _Check, voc: dict) -> Vocabulary:
    types: list[ParamType] = []
    values: list[Value] = []
    lifted_values: list[Value] = []  # after the others, so combinations read "cup+user+distance"
    tt = ck.table(voc, "vocabulary.types", None)
    for name in tt:
        key = f"vocabulary.types.{name}"
        t = ck.table(tt, key, ("phrase", "exact", "similar", "lifted", "unit", "range"))
        lifted = t.get("lifted", False)
        if not isinstance(lifted, bool):
            ck.fail(f"{key}.lifted", f"{key}.lifted must be true or false, got {lifted!r}")
        unit, low, high = None, None, None
        if lifted:
            unit = ck.string(t, f"{key}.unit", choices=("cm", "degrees"))
            low, high = ck.numbers(t, f"{key}.range", 2)
            if not 0 <= low < high:
                ck.fail(f"{key}.range", f"{key}.range must be [low, high] with 0 <= low < high, got {[low, high]}")
        elif "unit" in t or "range" in t:
            ck.fail(f"{key}.unit", "only a lifted type (lifted = true) has a unit and range")
        entry = _entry(ck, t, key)
        types.append(ParamType(name, ck.string(t, f"{key}.phrase"), entry, lifted, unit, low, high))
        if lifted:  # a lifted type's one value stands for the number asked at the end
            lifted_values.append(Value(name, name, ck.string(t, f"{key}.phrase"), entry, lifted=True))
    type_names = {t.name for t in types}
    vt = ck.table(voc, "vocabulary.values", None)
    for name in vt:
        key = f"vocabulary.values.{name}"
        t = ck.table(vt, key, ("type", "phrase", "exact", "similar"))
        ty = ck.string(t, f"{key}.type")
        if ty not in type_names or _lifted(types, ty):
            ck.fail(f"{key}.type", f"{key}.type must be a declared non-lifted type ({', '.join(sorted(type_names))}), "
                    f"got {ty!r}")
        if name in {v.name for v in values + lifted_values}:
            ck.fail(key, f"value {name!r} is declared twice (a lifted type's value has the type's name)")
        values.append(Value(name, ty, ck.string(t, f"{key}.phrase"), _entry(ck, t, key)))
    values += lifted_values
    functions: list[Function] = []
    ft = ck.table(voc, "vocabulary.functions", None)
    fw = ck.table(voc, "vocabulary.function_words", None, required=False)
    for name, args in ft.items():
        key = f"vocabulary.functions.{name}"
        if not isinstance(args, list) or not all(isinstance(a, str) for a in args):
            ck.fail(key, f"{key} must be an array of parameter type names, got {args!r}")
        for a in args:
            if a not in type_names:
                ck.fail(key, f"{name} takes an argument of unknown type {a!r}; types: {', '.join(sorted(type_names))}")
        if name not in SEMANTICS:
            ck.fail(key, f"the planner knows no constraint {name!r}; it knows {', '.join(SEMANTICS)}")
        problem = check_signature(name, [next(t for t in types if t.name == a) for a in args])
        if problem:
            ck.fail(key, problem)
        words = ck.table(fw, f"vocabulary.function_words.{name}", ("exact",), required=False)
        functions.append(Function(name, tuple(args), _entry(ck, words, f"vocabulary.function_words.{name}")))
    if not functions:
        ck.fail("vocabulary.functions", "the vocabulary needs at least one constraint function")
    for name in fw:
        if name not in ft:
            ck.fail(f"vocabulary.function_words.{name}", f"{name!r} is not one of the vocabulary's functions "
                    f"({', '.join(ft)})")
    for t in types:
        if not any(v.type == t.name for v in values):
            ck.fail(f"vocabulary.types.{t.name}", f"type {t.name!r} has no values")
    return Vocabulary(tuple(functions), tuple(types), tuple(values))


def _lifted(types: list[ParamType], name: str) -> bool:
    return any(t.name == name and t.lifted for t in types)


def _world(ck: _Check, w: dict, vocab: Vocabulary) -> World:
    width = ck.number(w, "world.width", low=10, high=1000)
    depth = ck.number(w, "world.depth", low=10, high=1000)
    cell = ck.number(w, "world.cell", low=1, high=min(width, depth))
    heights = ck.numbers(w, "world.heights")
    tilts = ck.numbers(w, "world.tilts")
    for key, seq in (("world.heights", heights), ("world.tilts", tilts)):
        if list(seq) != sorted(set(seq)) or seq[0] < 0:
            ck.fail(key, f"{key} must be increasing and non-negative, got {list(seq)}")
    held = ck.string(w, "world.held")
    things: dict[str, Thing] = {}
    objects = {v.name for v in vocab.values if not v.lifted}
    if held not in objects:
        ck.fail("world.held", f"world.held must be one of the vocabulary's values, got {held!r}")
    things[held] = Thing(held, "held")
    for section, allowed in (("objects", ("at", "radius", "size", "height", "surface", "was_at")),
                             ("humans", ("at", "comfort"))):
        tab = ck.table(w, f"world.{section}", None)
        for name in tab:
            key = f"world.{section}.{name}"
            t = ck.table(tab, key, allowed)
            if name not in objects or name == held:
                ck.fail(key, f"{name!r} must be a vocabulary value other than the held {held!r}")
            if section == "humans":
                things[name] = Thing(name, "person", ck.numbers(t, f"{key}.at", 2),
                                     comfort=ck.number(t, f"{key}.comfort", low=0, required=False))
            elif t.get("surface") is True:
                things[name] = Thing(name, "surface", (width / 2, depth / 2), size=(width, depth))
            else:
                at = ck.numbers(t, f"{key}.at", 2)
                size = ck.numbers(t, f"{key}.size", 2, required=False)
                radius = ck.number(t, f"{key}.radius", low=0, required=size is None)
                if (size is None) == (radius is None):
                    ck.fail(key, f"[{key}] needs exactly one of radius (a disc) or size (a box)")
                things[name] = Thing(name, "box" if size else "disc", at, radius or 0.0, size or (0.0, 0.0),
                                     ck.number(t, f"{key}.height", low=0), was_at=ck.numbers(t, f"{key}.was_at", 2,
                                                                                           required=False))
    for name in sorted(objects - set(things)):
        ck.fail(f"world.objects.{name}", f"the vocabulary value {name!r} has no place in the world: add "
                f"[world.objects.{name}] or [world.humans.{name}]")
    return World(width, depth, cell, heights, tilts, ck.number(w, "world.spill_angle", low=0, high=180),
                 ck.number(w, "world.upright_tolerance", low=0, high=90), held,
                 ck.number(w, "world.cup_height", low=0), ck.number(w, "world.cup_radius", low=0), things)


def _skill(ck: _Check, s: dict, world: World) -> Skill:
    start = ck.numbers(s, "skill.start", 4)
    demo = s.get("demonstration")
    if not isinstance(demo, list) or len(demo) < 2 or not all(
            isinstance(p, list) and len(p) == 4 and all(isinstance(x, (int, float)) for x in p) for p in demo):
        ck.fail("skill.demonstration", f"skill.demonstration must be at least two [x, y, z, tilt] keyframes, got {demo!r}")
    g = ck.table(s, "skill.goal", ("near", "within", "at", "min_height", "max_height", "min_tilt", "max_tilt"))
    near = g.get("near")
    if near is not None and near not in world.things:
        ck.fail("skill.goal.near", f"skill.goal.near must name something in the world, got {near!r}")
    goal = Goal(near, ck.number(g, "skill.goal.within", low=0, required=False),
                ck.numbers(g, "skill.goal.at", 2, required=False),
                *(ck.number(g, f"skill.goal.{k}", required=False) for k in ("min_height", "max_height", "min_tilt",
                                                                            "max_tilt")))
    if (goal.near is not None or goal.at is not None) and goal.within is None:
        ck.fail("skill.goal.within", "a goal with `near` or `at` needs `within` (cm)")
    c = ck.table(s, "skill.checks", ("spill", "pour_into", "comfort_of"))
    spill = c.get("spill", False)
    if not isinstance(spill, bool):
        ck.fail("skill.checks.spill", f"skill.checks.spill must be true or false, got {spill!r}")
    pour_into, comfort_of = c.get("pour_into"), c.get("comfort_of")
    if pour_into is not None and (pour_into not in world.things or world.things[pour_into].kind not in ("disc", "box")):
        ck.fail("skill.checks.pour_into", f"skill.checks.pour_into must name an object, got {pour_into!r}")
    if comfort_of is not None and (comfort_of not in world.things or world.things[comfort_of].comfort is None):
        ck.fail("skill.checks.comfort_of", f"skill.checks.comfort_of must name a person with a comfort distance, "
                f"got {comfort_of!r}")
    if spill and pour_into:
        ck.fail("skill.checks.spill", "a pouring skill cannot also forbid spilling: use one of spill, pour_into")
    if not (spill or pour_into or comfort_of):
        ck.fail("skill.checks", "give at least one failure check: spill, pour_into or comfort_of")
    return Skill(start, tuple(tuple(float(x) for x in p) for p in demo),
                 ck.number(s, "skill.demo_weight", low=0), ck.number(s, "skill.tilt_weight", low=1e-6),
                 ck.string(s, "skill.constrain_while", choices=("always", "pouring")), goal, spill, pour_into,
                 comfort_of)


def _target(ck: _Check, text: str, vocab: Vocabulary) -> Constraint | None:
    try:
        name, _ = parse_call(text)
    except ValueError as exc:
        ck.fail("task.target", str(exc))
    if vocab.function(name) is None:
        return None  # a vocabulary that cannot express the repair: PARSEC must say so, not cycle
    try:
        return vocab.constraint(text)
    except ValueError as exc:
        ck.fail("task.target", str(exc))


def load_tabletop(path: str | Path) -> TabletopDomain:
    return load_input(path, parse_tabletop, DomainError)
