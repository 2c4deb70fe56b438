"""Tables shared by the RARE domain files (``sudoku`` and ``two-rewards``), validated.

``[player]``, ``[belief]``, ``[costs]``, ``[coach]`` and the optional ``[compliance]`` table are
parsed here; each domain's loader handles its own world. Every problem raises
:class:`~coachbot.errors.DomainError` naming the file, line and key.

The compliance model (how often a simulated player heeds a warning, with or without a reason)
is a property of the *simulated player*, not of the coach. Its parameters live in
``domains/rare/compliance.toml``; a domain file may override them with its own ``[compliance]``
table. Sessions attach the parameters they used to their log, so a log replays on its own.
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Self, TypeVar

from coachbot.errors import DomainError, read_text
from coachbot.mind.factors import HypothesisSpace
from coachbot.paths import domains_dir
from coachbot.sim.domain_text import DomainText

OBSERVATIONS = ("bayes", "thesis")
PHRASINGS = ("natural", "algorithm1")
CONDITIONS = ("none", "control", "justification")
_D = TypeVar("_D")


@dataclass(frozen=True)
class PlayerParams:
    """The simulated player: Boltzmann rationality, and (optionally) which factors it lacks or imagines."""

    beta: float
    lacks: str | None
    believes: tuple[str, ...]


def simulated_comprehension(space, factors, player: PlayerParams, rng) -> int:
    """The simulated player's comprehension bit mask: the truth, minus the factor it lacks (a random
    real factor when ``player.lacks`` is absent), plus the imagined factors it believes.

    ``factors`` are the domain's factor wrappers (each with a ``.factor``: a
    :class:`~coachbot.mind.factors.Factor`), in the order of ``space``. ``rng`` is drawn from only
    when a random factor is needed, so sessions stay reproducible seed for seed.

    Example:
        >>> import numpy as np
        >>> from types import SimpleNamespace as NS
        >>> from coachbot.mind.factors import Factor, HypothesisSpace
        >>> fs = [NS(factor=Factor("row", "the row rule", "")), NS(factor=Factor("adj", "adjacency", ""))]
        >>> space = HypothesisSpace(tuple(f.factor for f in fs))
        >>> space.ids(simulated_comprehension(space, fs, PlayerParams(1.0, "row", ()), np.random.default_rng(0)))
        ('adj',)
    """
    real = [i for i, f in enumerate(factors) if not f.factor.imagined]
    lacks = player.lacks
    if lacks is None and real:
        lacks = factors[real[int(rng.integers(len(real)))]].factor.id
    h = space.truth
    if lacks is not None:
        h &= ~(1 << space.position(lacks))
    for b in player.believes:
        h |= 1 << space.position(b)
    return h


@dataclass(frozen=True)
class BeliefParams:
    """The coach's model of the player: observation function, stickiness, learning after an explanation."""

    observation: str
    sticky: float
    learn: float


@dataclass(frozen=True)
class Costs:
    """The one-step intervention rule's costs (the thesis's RARE-POMDP costs): of interrupting, and of the task
    failing (Sudoku) / nothing (grids)."""

    interrupt: float
    failure: float


@dataclass(frozen=True)
class Compliance:
    """How a simulated player reacts to a warning, by condition.

    Attributes:
        heed_control: P(return the block / change course) after a warning without a reason.
        heed_justification: The same after a warning that says which rule would break.
        learn_control: P(learning the missing factor) from a warning without a reason.
        learn_justification: P(learning it) from a justified warning.
        source: Where the parameters came from.
    """

    heed_control: float
    heed_justification: float
    learn_control: float
    learn_justification: float
    source: str = field(default="", compare=False)

    def heed(self, condition: str) -> float:
        return self.heed_justification if condition == "justification" else self.heed_control

    def learn(self, condition: str) -> float:
        return self.learn_justification if condition == "justification" else self.learn_control

    def to_toml(self) -> str:
        return ("[compliance]\n"
                f"heed_control = {self.heed_control!r}\nheed_justification = {self.heed_justification!r}\n"
                f"learn_control = {self.learn_control!r}\nlearn_justification = {self.learn_justification!r}\n")


def line_of(text: str, needle: str, start: int = 0) -> int | None:
    """1-based number of the first line at or after ``start`` whose stripped text starts with ``needle``."""
    for number, line in enumerate(text.splitlines()[start:], start=start + 1):
        if line.strip().startswith(needle):
            return number
    return None


class Reader:
    """Typed access to one table of a domain file, with errors naming file, line and key."""

    def __init__(self, text: str, path: str, table: dict[str, Any], name: str, allowed: set[str], *,
                 line: int | None = None):
        self.text, self.path, self.table, self.name = text, path, table, name
        self.line = line if line is not None else line_of(text, f"[{name}]")
        unknown = sorted(set(table) - allowed)
        if unknown:
            raise DomainError(path, f"unknown key(s) {unknown} in [{name}]; expected some of {sorted(allowed)}",
                              line=self._key_line(unknown[0]), key=f"{name}.{unknown[0]}")

    def _key_line(self, key: str) -> int | None:
        start = (self.line or 1) - 1
        return line_of(self.text, f"{key} ", start) or line_of(self.text, f"{key}=", start) or self.line

    def fail(self, key: str, message: str):
        raise DomainError(self.path, message, line=self._key_line(key), key=f"{self.name}.{key}")

    def number(self, key: str, default: float | None = None, *, low: float | None = None,
               high: float | None = None, low_open: bool = False, high_open: bool = False) -> float:
        if key not in self.table:
            if default is None:
                self.fail(key, f"missing required number `{key}`")
            return float(default)
        v = self.table[key]
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            self.fail(key, f"expected a number, got {v!r}")
        lo_bad = low is not None and (v <= low if low_open else v < low)
        hi_bad = high is not None and (v >= high if high_open else v > high)
        if lo_bad or hi_bad:
            lo = "" if low is None else ("(" if low_open else "[") + f"{low:g}"
            hi = "" if high is None else f"{high:g}" + (")" if high_open else "]")
            self.fail(key, f"expected a number in {lo or '(-inf'}, {hi or 'inf)'}, got {v!r}")
        return float(v)

    def integer(self, key: str, default: int | None = None, *, low: int = 0, high: int | None = None) -> int:
        if key not in self.table:
            if default is None:
                self.fail(key, f"missing required integer `{key}`")
            return int(default)
        v = self.table[key]
        if isinstance(v, bool) or not isinstance(v, int) or v < low:
            self.fail(key, f"expected an integer >= {low}, got {v!r}")
        if high is not None and v > high:
            self.fail(key, f"expected an integer <= {high}, got {v!r}")
        return int(v)

    def string(self, key: str, default: str | None = None, *, choices: tuple[str, ...] | None = None) -> str:
        if key not in self.table:
            if default is None:
                self.fail(key, f"missing required string `{key}`")
            return default
        v = self.table[key]
        if not isinstance(v, str) or not v.strip():
            self.fail(key, f"expected a non-empty string, got {v!r}")
        if choices is not None and v not in choices:
            self.fail(key, f"expected one of {list(choices)}, got {v!r}")
        return v

    def boolean(self, key: str, default: bool) -> bool:
        v = self.table.get(key, default)
        if not isinstance(v, bool):
            self.fail(key, f"expected true or false, got {v!r}")
        return v

    def strings(self, key: str) -> tuple[str, ...]:
        v = self.table.get(key, [])
        if not isinstance(v, list) or not all(isinstance(x, str) for x in v):
            self.fail(key, f"expected a list of strings, got {v!r}")
        return tuple(v)


def table(data: dict[str, Any], name: str, path: str, text: str) -> dict[str, Any]:
    t = data.get(name, {})
    if not isinstance(t, dict):
        raise DomainError(path, f"[{name}] must be a table", line=line_of(text, name), key=name)
    return t


def load_toml(text: str, path: str | Path) -> dict[str, Any]:
    """The TOML document ``text``; a :class:`DomainError` naming ``path`` and the line if it is not valid."""
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise DomainError(path, f"not valid TOML: {exc}", line=getattr(exc, "lineno", None)) from exc


def parse_scenario(data: dict[str, Any], path: str, text: str, scenario_id: str) -> dict[str, str]:
    """``[scenario]``: check its ``id`` is ``scenario_id``; the :class:`DomainText` fields of the file."""
    sc = Reader(text, path, table(data, "scenario", path, text), "scenario", {"id", "name", "description"})
    if sc.table.get("id") != scenario_id:
        sc.fail("id", f"expected id = {scenario_id!r}, got {sc.table.get('id')!r}")
    name = sc.string("name")
    description = sc.table.get("description", "")
    if not isinstance(description, str):
        sc.fail("description", f"expected a string, got {description!r}")
    return {"path": path, "source": text, "name": name, "description": description}


def load_domain(path: str | Path, parse: Callable[[str, str], _D]) -> _D:
    """Read the domain file at ``path`` and ``parse(text, path)`` it (``"domain file not found"`` if it is none)."""
    p = Path(path)
    if not p.is_file():
        raise DomainError(p, "domain file not found")
    return parse(read_text(p), str(p))


@dataclass(frozen=True, eq=False)
class RareDomain(DomainText):
    """What the RARE domains (two-rewards, sudoku) share: their factors (each wrapping a
    :class:`~coachbot.mind.factors.Factor`) and the tables of :func:`parse_rare_tables`; the hypothesis
    space of the factors, and a compliance override."""

    factors: tuple[Any, ...]
    player: PlayerParams
    belief: BeliefParams
    costs: Costs
    phrasing: str
    compliance: Compliance | None

    @property
    def space(self) -> HypothesisSpace:
        return HypothesisSpace(tuple(f.factor for f in self.factors))

    def with_compliance(self, compliance: Compliance) -> Self:
        return replace(self, compliance=compliance)


def parse_player(data, path, text, factor_ids: set[str]) -> PlayerParams:
    r = Reader(text, path, table(data, "player", path, text), "player", {"beta", "lacks", "believes"})
    beta = r.number("beta", 1.0, low=0.0)
    lacks = r.table.get("lacks")
    if lacks is not None and (not isinstance(lacks, str) or lacks not in factor_ids):
        r.fail("lacks", f"expected one of the factor ids {sorted(factor_ids)}, got {lacks!r}")
    believes = r.strings("believes")
    for b in believes:
        if b not in factor_ids:
            r.fail("believes", f"unknown factor id {b!r}; factors are {sorted(factor_ids)}")
    return PlayerParams(beta, lacks, believes)


def parse_belief(data, path, text) -> BeliefParams:
    r = Reader(text, path, table(data, "belief", path, text), "belief", {"observation", "sticky", "learn"})
    return BeliefParams(r.string("observation", "bayes", choices=OBSERVATIONS),
                        r.number("sticky", 0.0, low=0.0, high=0.5, high_open=True),
                        r.number("learn", 0.8, low=0.0, high=1.0))


def parse_costs(data, path, text, *, failure_default: float) -> Costs:
    r = Reader(text, path, table(data, "costs", path, text), "costs", {"interrupt", "failure"})
    return Costs(r.number("interrupt", 5.0, low=0.0), r.number("failure", failure_default, low=0.0))


def parse_coach(data, path, text) -> str:
    r = Reader(text, path, table(data, "coach", path, text), "coach", {"phrasing"})
    return r.string("phrasing", "natural", choices=PHRASINGS)


def parse_compliance(data: dict[str, Any], path: str, text: str) -> Compliance | None:
    """The ``[compliance]`` table of ``data``, or None when there is none."""
    if "compliance" not in data:
        return None
    keys = {"heed_control", "heed_justification", "learn_control", "learn_justification"}
    r = Reader(text, path, table(data, "compliance", path, text), "compliance", keys)
    missing = sorted(keys - set(r.table))
    if missing:
        r.fail(missing[0], f"missing {missing}; the compliance model needs all of {sorted(keys)}")
    return Compliance(*(r.number(k, low=0.0, high=1.0) for k in
                        ("heed_control", "heed_justification", "learn_control", "learn_justification")),
                      source=path)


def parse_rare_tables(data: dict[str, Any], path: str, text: str, factors: tuple[Any, ...], *,
                      failure_default: float) -> dict[str, Any]:
    """The :class:`RareDomain` fields of a domain file whose ``factors`` are read: ``[player]`` (which may
    lack only a real factor), ``[belief]``, ``[costs]``, ``[coach]`` and the optional ``[compliance]``."""
    player = parse_player(data, path, text, {f.factor.id for f in factors})
    if player.lacks is not None and next(f for f in factors if f.factor.id == player.lacks).factor.imagined:
        raise DomainError(path, f"[player] lacks must name a real factor, {player.lacks!r} is imagined",
                          line=line_of(text, "lacks"), key="player.lacks")
    return {"factors": factors, "player": player, "belief": parse_belief(data, path, text),
            "costs": parse_costs(data, path, text, failure_default=failure_default),
            "phrasing": parse_coach(data, path, text), "compliance": parse_compliance(data, path, text)}


def compliance_path() -> Path:
    return domains_dir() / "rare" / "compliance.toml"


def load_compliance(path: str | Path | None = None) -> Compliance:
    """Read the compliance model file (``domains/rare/compliance.toml`` by default)."""
    p = Path(path) if path is not None else compliance_path()
    if not p.is_file():
        raise DomainError(p, "compliance model file not found")
    text = read_text(p)
    data = load_toml(text, p)
    extra = sorted(set(data) - {"compliance"})
    if extra:
        raise DomainError(p, f"unknown table(s) {extra}; expected only [compliance]", key=extra[0])
    model = parse_compliance(data, str(p), text)
    if model is None:
        raise DomainError(p, "missing [compliance] table", key="compliance")
    return model
