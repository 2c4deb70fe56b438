"""The ``two-rewards`` domain format: a gridworld whose reward is a sum of cell factors.

Thesis Fig. 3.2: a +10 reward in the top-left cell (r1) and a +100 in the top-right (r2). Each
factor is a cell with a reward for entering it; a factor may mark its cell terminal (the world's
dynamics: every hypothesis knows the episode ends there) and may be *imagined* (a reward the
player believes in that is not there; imagined factors cannot be terminal). The format is
documented at the top of ``domains/two-rewards/fig32.toml``.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np

from coachbot.errors import DomainError
from coachbot.limits import MAX_STEPS
from coachbot.mind.factors import Factor
from coachbot.mind.grid_policies import GridHypotheses
from coachbot.planning.grid import GridMDP, grid_mdp
from coachbot.sim.rare_params import (
    RareDomain, Reader, load_domain, load_toml, parse_rare_tables, parse_scenario, table,
)

SCENARIO_ID = "two-rewards"
_TOP = {"scenario", "map", "dynamics", "player", "belief", "costs", "coach", "factor", "compliance"}
Cell = tuple[int, int]


@dataclass(frozen=True)
class GridFactor:
    """A reward factor on a cell: ``reward`` for entering ``cell``; ``place`` is how to say where it is."""

    factor: Factor
    cell: Cell
    reward: float
    terminal: bool
    place: str


@dataclass(frozen=True, eq=False)
class TwoRewardsDomain(RareDomain):
    """A validated two-rewards domain file."""

    factors: tuple[GridFactor, ...]
    passable: np.ndarray
    start: Cell
    step_reward: float
    slip: float
    gamma: float
    max_steps: int

    @cached_property
    def terminal(self) -> np.ndarray:
        t = np.zeros(self.passable.shape, dtype=bool)
        for f in self.factors:
            if f.terminal:
                t[f.cell] = True
        return t

    @cached_property
    def true_grid(self) -> GridMDP:
        """The world with its true reward (real factors only)."""
        enter = np.zeros(self.passable.shape)
        for f in self.factors:
            if not f.factor.imagined:
                enter[f.cell] += f.reward
        return grid_mdp(self.passable, enter_reward=enter, terminal=self.terminal, step_reward=self.step_reward,
                        slip=self.slip, gamma=self.gamma)

    def hypotheses(self) -> GridHypotheses:
        """A fresh policy cache for the hypotheses over this domain's factors."""
        g = self.true_grid
        fe = np.zeros((len(self.factors), g.mdp.n_states))
        for i, f in enumerate(self.factors):
            fe[i, g.state_of(f.cell)] = f.reward
        return GridHypotheses(g, fe, self.step_reward, self.player.beta)



def parse_two_rewards(text: str, path: str = "<string>") -> TwoRewardsDomain:
    """Parse and validate a two-rewards domain file; raise :class:`DomainError` on any problem."""
    data = load_toml(text, path)
    extra = sorted(set(data) - _TOP)
    if extra:
        raise DomainError(path, f"unknown table(s) {extra}; expected some of {sorted(_TOP)}", key=extra[0])
    text_fields = parse_scenario(data, path, text, SCENARIO_ID)

    m = Reader(text, path, table(data, "map", path, text), "map", {"rows"})
    rows = m.table.get("rows")
    if not isinstance(rows, list) or not rows or not all(isinstance(r, str) and r for r in rows):
        m.fail("rows", f"expected a list of equal-length strings of '#', '.' and one 'S', got {rows!r}")
    if len({len(r) for r in rows}) != 1:
        m.fail("rows", f"rows must all have the same length, got lengths {[len(r) for r in rows]}")
    bad = sorted({ch for r in rows for ch in r} - set("#.S"))
    if bad:
        m.fail("rows", f"unknown map characters {bad}; expected '#' (wall), '.' (floor), 'S' (start)")
    starts = [(r, c) for r, row in enumerate(rows) for c, ch in enumerate(row) if ch == "S"]
    if len(starts) != 1:
        m.fail("rows", f"expected exactly one 'S', found {len(starts)}")
    passable = np.array([[ch != "#" for ch in row] for row in rows])

    d = Reader(text, path, table(data, "dynamics", path, text), "dynamics",
               {"step_reward", "slip", "gamma", "max_steps"})
    step_reward = d.number("step_reward", -1.0)
    slip = d.number("slip", 0.0, low=0.0, high=1.0, high_open=True)
    gamma = d.number("gamma", 0.95, low=0.0, high=1.0, low_open=True)
    max_steps = d.integer("max_steps", 50, low=1, high=MAX_STEPS)

    factors = _parse_factors(data, path, text, passable, starts[0])
    return TwoRewardsDomain(**text_fields, **parse_rare_tables(data, path, text, factors, failure_default=0.0),
                            passable=passable, start=starts[0], step_reward=step_reward, slip=slip, gamma=gamma,
                            max_steps=max_steps)


def _parse_factors(data, path: str, text: str, passable: np.ndarray, start: Cell) -> tuple[GridFactor, ...]:
    raw = data.get("factor", [])
    if not isinstance(raw, list):
        raise DomainError(path, "factors must be written as [[factor]] tables", key="factor")
    starts = [i for i, l in enumerate(text.splitlines()) if l.strip() == "[[factor]]"]
    out: list[GridFactor] = []
    cells: set[Cell] = set()
    for n, t in enumerate(raw):
        r = Reader(text, path, t, f"factor[{n}]", {"id", "at", "reward", "terminal", "imagined", "name", "phrase",
                                                   "place"}, line=starts[n] + 1 if n < len(starts) else None)
        fid = r.string("id")
        if fid in {f.factor.id for f in out}:
            r.fail("id", f"duplicate factor id {fid!r}")
        at = t.get("at")
        h, w = passable.shape
        if (not isinstance(at, list) or len(at) != 2 or not all(isinstance(v, int) and not isinstance(v, bool) for v in at)
                or not (0 <= at[0] < h and 0 <= at[1] < w)):
            r.fail("at", f"expected [row, col] inside the {h}x{w} map, got {at!r}")
        cell = (at[0], at[1])
        if not passable[cell]:
            r.fail("at", f"cell {list(cell)} is a wall")
        if cell == start:
            r.fail("at", f"cell {list(cell)} is the start")
        if cell in cells:
            r.fail("at", f"two factors on cell {list(cell)}")
        cells.add(cell)
        imagined = r.boolean("imagined", False)
        terminal = r.boolean("terminal", not imagined)
        if imagined and terminal:
            r.fail("terminal", "an imagined factor cannot end the episode: the world's dynamics are real")
        out.append(GridFactor(Factor(fid, r.string("name"), r.string("phrase"), imagined), cell,
                              r.number("reward"), terminal, r.string("place")))
    if len(out) > 12:
        raise DomainError(path, f"at most 12 factors (4,096 hypotheses), got {len(out)}", key="factor")
    return tuple(out)


def load_two_rewards(path: str | Path) -> TwoRewardsDomain:
    return load_domain(path, parse_two_rewards)
