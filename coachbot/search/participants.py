"""Simulated participants for the search-game studies: compliance from justification type and trust.

The model and its parameters live in ``domains/participants_search.toml`` (its header states the
model). A participant sees what a real one would: the coach's current suggestion, whether it just
changed, and the justification given with it, if any. It answers with a typed move, so the
session under study is driven exactly as a person at the terminal would drive it.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from coachbot.errors import DomainError, read_text
from coachbot.explain.justify import TYPES

_SECTIONS = {"trust": {"initial_a", "initial_b", "gain", "loss", "unjustified_change"},
             "compliance": {"base", "trust_weight", "changed_unjustified", "justified"},
             "seconds": {"base", "changed", "noise", *TYPES}}


@dataclass(frozen=True)
class ParticipantModel:
    """The parameters of the compliance and trust model (see the module docstring)."""

    initial_a: float
    initial_b: float
    gain: float
    loss: float
    unjustified_change: float
    base: float
    trust_weight: float
    changed_unjustified: float
    justified: dict
    seconds: dict


def parse_participants(text: str, path: str) -> ParticipantModel:
    """Parse the participants file; a missing or non-numeric parameter is a :class:`DomainError`."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise DomainError(path, f"not valid TOML: {exc}") from exc

    def num(section: str, key: str, table: dict | None = None) -> float:
        t = data.get(section, {}) if table is None else table
        v = t.get(key)
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise DomainError(path, f"expected a number, got {v!r}", key=f"{section}.{key}")
        return float(v)

    for section, keys in _SECTIONS.items():
        extra = set(data.get(section, {})) - keys
        if extra:
            raise DomainError(path, f"unknown keys {sorted(extra)}", key=section)
    justified = data.get("compliance", {}).get("justified", {})
    return ParticipantModel(
        num("trust", "initial_a"), num("trust", "initial_b"), num("trust", "gain"), num("trust", "loss"),
        num("trust", "unjustified_change"), num("compliance", "base"), num("compliance", "trust_weight"),
        num("compliance", "changed_unjustified"),
        {k: num("compliance.justified", k, justified) for k in TYPES},
        {k: num("seconds", k) for k in ("base", "changed", "noise", *TYPES)})


def load_participants(path: str | Path) -> ParticipantModel:
    p = Path(path)
    if not p.is_file():
        raise DomainError(p, "participants file not found")
    return parse_participants(read_text(p), str(p))


def _sigmoid(x: float) -> float:
    return 1.0 / (1.0 + math.exp(-x))


@dataclass
class Participant:
    """One simulated person playing a search game."""

    model: ParticipantModel
    rng: np.random.Generator
    trust: float = 0.0
    plan: list = field(default_factory=list)  # cells of the last suggestion they accepted

    def __post_init__(self) -> None:
        self.trust = float(self.rng.beta(self.model.initial_a, self.model.initial_b))

    def comply_probability(self, changed: bool, justification: str | None) -> float:
        m = self.model
        effect = m.justified[justification] if justification else (m.changed_unjustified if changed else 0.0)
        return _sigmoid(m.base + m.trust_weight * (self.trust - 0.5) + effect)

    def decide(self, here: tuple, suggestion: list, actions: list, changed: bool, justification: str | None,
               goal: str, settled: bool, legal: list[str]) -> tuple[str, bool, float]:
        """Return (typed move, complied, seconds) for this turn."""
        m = self.model
        if changed and justification is None:
            self.trust = max(0.0, self.trust - m.unjustified_change)
        comply = bool(actions) and self.rng.random() < self.comply_probability(changed, justification)
        s = m.seconds
        seconds = s["base"] + (s["changed"] if changed else 0.0) + (s[justification] if justification else 0.0)
        seconds = max(0.2, seconds + float(self.rng.normal(0.0, s["noise"])))
        if comply:
            self.plan = list(suggestion)
            return actions[0], True, seconds
        return self._own_move(here, goal, settled, legal), False, seconds

    def _own_move(self, here: tuple, goal: str, settled: bool, legal: list[str]) -> str:
        """Keep to their own plan: the next step of the last suggestion they accepted, else wander."""
        if here in self.plan:
            i = self.plan.index(here)
            if i == len(self.plan) - 1 and not settled:
                return goal
            if i + 1 < len(self.plan):
                nxt = self.plan[i + 1]
                d = (nxt[0] - here[0], nxt[1] - here[1])
                name = {(-1, 0): "north", (1, 0): "south", (0, 1): "east", (0, -1): "west"}.get(d)
                if name in legal:
                    return name
        return legal[int(self.rng.integers(len(legal)))] if legal else goal

    def after_dig(self, at_suggested_goal: bool, hit: bool) -> None:
        if at_suggested_goal:
            m = self.model
            self.trust = min(1.0, self.trust + m.gain) if hit else max(0.0, self.trust - m.loss)
