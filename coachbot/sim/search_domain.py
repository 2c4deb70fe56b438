"""The domain-file format shared by the search games (``minesweeper``, ``treasure``).

Limits (:mod:`coachbot.limits`): maps at most 200x200, ``drones.count`` and ``drones.speed`` at most
50, ``game.max_turns`` at most 10,000.

A file is TOML::

    [scenario]
    id = "minesweeper"           # or "treasure"
    name = "Field A"

    [map]                        # '.' open, '#' obstacle, 'M' / 'T' a hidden mine / treasure,
    rows = ["H..T.", ...]        # 'H' the human's start, 'D' a drone's start (else the human's)

    [targets]
    count = 4                    # with none marked in the map: hidden at random (from the session seed)

    [sensor]
    false_positive = 0.1         # P(reading "target" | empty square)
    false_negative = 0.01        # P(reading "empty" | target)

    [drones]
    count = 1
    speed = 3                    # squares per human action

    [game]
    max_turns = 60
    found_points = 10            # score of a defused mine / dug treasure
    lost_points = -20            # score of a detonated mine

    [mars]      robot_alpha, robot_beta, robot_gamma, human_alpha, human_beta, human_gamma, outside
    [voi]       alpha, beta, gamma, kappa, cost, discount, timing ("always" | "every" | "voi"), every
    [chooser]   threshold, prior_hits, prior_misses, scope ("global" | "local")

Every section but ``[scenario]`` and ``[map]`` is optional. Unknown keys are errors, and every
error is a :class:`~coachbot.errors.DomainError` naming the file, line and key: a sensor rate
outside [0, 1], a reward weight outside [0, 1e6], a map with no target the human can reach, more
targets than the reachable open squares.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from typing import Any

import numpy as np

from coachbot.errors import DomainError
from coachbot.explain.justify import ChooserParams
from coachbot.explain.voi import VOIParams
from coachbot.limits import MAX_DRONES, MAX_MAP_SIDE, MAX_SPEED, MAX_STEPS
from coachbot.search.grid import SearchMap
from coachbot.search.mars import PlannerConfig
from coachbot.search.rewards import HumanParams, RobotParams
from coachbot.sim.domain_text import key_lines

Cell = tuple[int, int]

#: Largest reward weight or score a file may give: far above any sensible value, and small enough
#: that values summed over a game's turns stay far from float overflow.
MAX_WEIGHT = 1e6

_SECTIONS: dict[str, set[str]] = {
    "scenario": {"id", "name"},
    "map": {"rows"},
    "targets": {"count"},
    "sensor": {"false_positive", "false_negative"},
    "drones": {"count", "speed"},
    "game": {"max_turns", "found_points", "lost_points"},
    "mars": {"robot_alpha", "robot_beta", "robot_gamma", "human_alpha", "human_beta", "human_gamma", "outside"},
    "voi": {"alpha", "beta", "gamma", "kappa", "cost", "discount", "timing", "every"},
    "chooser": {"threshold", "prior_hits", "prior_misses", "scope"},
}

#: What both search games' coaches default to: MARS's weights (each game adds its own human alpha
#: and value outside the map to :data:`MARS_DEFAULTS`), the VOI timing of the justifications and
#: their chooser.
MARS_DEFAULTS = {"robot_alpha": 10.0, "robot_beta": 0.05, "robot_gamma": 0.9, "human_beta": 10.0, "human_gamma": 0.9}
COACH_DEFAULTS: dict[str, dict[str, Any]] = {
    "voi": {"alpha": 0.5, "beta": 1.0, "gamma": 0.3, "kappa": 0.7, "cost": 1.5, "discount": 0.7, "timing": "voi",
            "every": 4},
    "chooser": {"threshold": 2.0, "prior_hits": 1.0, "prior_misses": 1.0, "scope": "global"},
}


@dataclass(frozen=True, eq=False)
class SearchDomain:
    """A parsed search-game domain file (see the module docstring)."""

    scenario: str
    name: str
    path: str
    source: str
    passable: np.ndarray
    targets: tuple[Cell, ...]
    n_targets: int
    human_start: Cell
    drone_starts: tuple[Cell, ...]
    fp: float
    fn: float
    drones: int
    speed: int
    max_turns: int
    found_points: float
    lost_points: float
    planner: PlannerConfig
    voi: VOIParams
    chooser: ChooserParams

    @property
    def height(self) -> int:
        return int(self.passable.shape[0])

    @property
    def width(self) -> int:
        return int(self.passable.shape[1])


def _line(text: str, needle: str) -> int | None:
    for i, line in enumerate(text.splitlines(), start=1):
        if needle in line:
            return i
    return None


def parse_search_domain(text: str, path: str, *, scenario: str, goal_action: str,
                        defaults: dict[str, dict[str, Any]], target_char: str = "T") -> SearchDomain:
    """Parse and validate a search-game domain file; ``defaults`` fill the optional sections."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise DomainError(path, f"not valid TOML: {exc}", line=getattr(exc, "lineno", None)) from exc

    lines = key_lines(text)

    def err(msg: str, key: str) -> DomainError:
        line = lines.get(key) or lines.get(key.split(".")[0]) or _line(text, key.split(".")[-1])
        return DomainError(path, msg, line=line, key=key)

    for section, table in data.items():
        if section not in _SECTIONS:
            raise DomainError(path, f"unknown section [{section}]; expected {sorted(_SECTIONS)}",
                              line=_line(text, f"[{section}]"), key=section)
        if not isinstance(table, dict):
            raise err(f"[{section}] must be a table", section)
        extra = set(table) - _SECTIONS[section]
        if extra:
            k = sorted(extra)[0]
            raise err(f"unknown key {k!r}; expected one of {sorted(_SECTIONS[section])}", f"{section}.{k}")
    sid = data.get("scenario", {}).get("id")
    if sid != scenario:
        raise err(f"[scenario] id must be {scenario!r}, got {sid!r}", "scenario.id")
    name = data["scenario"].get("name", path)
    if not isinstance(name, str) or not name.strip():
        raise err(f"expected a non-empty string, got {name!r}", "scenario.name")

    def get(section: str, key: str, kind: type, check=None):
        raw = data.get(section, {}).get(key, defaults.get(section, {}).get(key))
        if raw is None:
            raise err(f"missing {section}.{key}", f"{section}.{key}")
        ok = isinstance(raw, kind) and not isinstance(raw, bool) if kind is not bool else isinstance(raw, bool)
        if kind is float and isinstance(raw, int) and not isinstance(raw, bool):
            raw, ok = float(raw), True
        if not ok:
            raise err(f"expected {kind.__name__}, got {raw!r}", f"{section}.{key}")
        if kind is float and not math.isfinite(raw):
            raise err(f"expected a finite number, got {raw!r}", f"{section}.{key}")
        if check is not None:
            problem = check(raw)
            if problem:
                raise err(f"{problem}, got {raw!r}", f"{section}.{key}")
        return raw

    prob = lambda v: None if 0.0 <= v <= 1.0 else "must be a probability in [0, 1]"  # noqa: E731
    positive = lambda v: None if v > 0 else "must be > 0"  # noqa: E731
    at_most = lambda high: lambda v: positive(v) or (None if v <= high else f"must be at most {high}")  # noqa: E731
    discount = lambda v: None if 0.0 < v < 1.0 else "must be in (0, 1)"  # noqa: E731
    weight = lambda v: None if 0.0 <= v <= MAX_WEIGHT else f"must be a weight in [0, {MAX_WEIGHT:.0f}]"  # noqa: E731
    points = lambda v: None if abs(v) <= MAX_WEIGHT else f"must be a score in [-{MAX_WEIGHT:.0f}, {MAX_WEIGHT:.0f}]"  # noqa: E731

    rows = data.get("map", {}).get("rows")
    if not isinstance(rows, list) or not rows or not all(isinstance(r, str) and r for r in rows):
        raise err("[map] rows must be a non-empty list of strings", "map.rows")
    width = len(rows[0])
    if len(rows) > MAX_MAP_SIDE or max(len(r) for r in rows) > MAX_MAP_SIDE:  # coachbot.limits
        raise err(f"the map is {len(rows)} rows of up to {max(len(r) for r in rows)} characters; maps are at most "
                  f"{MAX_MAP_SIDE}x{MAX_MAP_SIDE}", "map.rows")
    for i, r in enumerate(rows):
        if len(r) != width:
            raise err(f"row {i} has {len(r)} characters, row 0 has {width}", "map.rows")
        bad = set(r) - set(".#HD" + target_char)
        if bad:
            raise err(f"row {i} has unknown characters {sorted(bad)}; use . # {target_char} H D", "map.rows")
    grid = np.array([list(r) for r in rows])
    passable = grid != "#"
    cells = lambda ch: tuple((int(a), int(b)) for a, b in np.argwhere(grid == ch))  # noqa: E731
    humans = cells("H")
    if len(humans) != 1:
        raise err(f"the map needs exactly one 'H' (the human's start), found {len(humans)}", "map.rows")
    human = humans[0]
    marked = cells(target_char)
    m = SearchMap(passable)
    reach = np.isfinite(m.hops(m.state_of(human)))
    reachable_cells = {m.cell_of(s) for s in np.flatnonzero(reach)}
    if marked:
        if "count" in data.get("targets", {}) and data["targets"]["count"] != len(marked):
            raise err(f"count {data['targets']['count']} disagrees with the {len(marked)} '{target_char}' in the map",
                      "targets.count")
        n_targets = len(marked)
    else:
        n_targets = get("targets", "count", int, positive)
        # Random targets go on squares the human can reach, never on the start (the session's
        # _new_world): more than that cannot be placed, so say so here instead of placing fewer.
        room = len(reachable_cells) - 1
        if n_targets > room:
            raise err(f"{n_targets} targets but only {room} open squares the human can reach (the start "
                      f"'H' excluded)", "targets.count")
    if marked and not any(c in reachable_cells for c in marked):
        raise err("no target can be reached from the human's start 'H'", "map.rows")
    if not marked and len(reachable_cells) < 1:
        raise err("the human's start 'H' reaches no open square", "map.rows")
    n_drones = get("drones", "count", int, at_most(MAX_DRONES))
    starts = cells("D") or (human,) * n_drones
    if len(starts) not in (n_drones,):
        raise err(f"{len(starts)} 'D' in the map for drones.count = {n_drones}", "drones.count")

    planner = PlannerConfig(
        robot=RobotParams(get("mars", "robot_alpha", float, weight), get("mars", "robot_beta", float, weight),
                          get("mars", "robot_gamma", float, discount)),
        human=HumanParams(get("mars", "human_alpha", float, weight), get("mars", "human_beta", float, weight),
                          get("mars", "human_gamma", float, discount)),
        outside=get("mars", "outside", float, prob), goal_action=goal_action)
    timing = get("voi", "timing", str, lambda v: None if v in ("always", "every", "voi") else
                 "must be 'always', 'every' or 'voi'")
    voi = VOIParams(get("voi", "alpha", float, weight), get("voi", "beta", float, weight),
                    get("voi", "gamma", float, weight), get("voi", "kappa", float, weight),
                    get("voi", "cost", float, weight), get("voi", "discount", float, prob),
                    timing, get("voi", "every", int, positive))
    chooser = ChooserParams(get("chooser", "threshold", float, positive), get("chooser", "prior_hits", float, positive),
                            get("chooser", "prior_misses", float, positive),
                            get("chooser", "scope", str, lambda v: None if v in ("global", "local") else
                                "must be 'global' or 'local'"))
    return SearchDomain(
        scenario=scenario, name=str(name), path=str(path), source=text, passable=passable, targets=marked,
        n_targets=n_targets, human_start=human, drone_starts=tuple(starts),
        fp=get("sensor", "false_positive", float, prob), fn=get("sensor", "false_negative", float, prob),
        drones=n_drones, speed=get("drones", "speed", int, at_most(MAX_SPEED)),
        max_turns=get("game", "max_turns", int, at_most(MAX_STEPS)),
        found_points=get("game", "found_points", float, points), lost_points=get("game", "lost_points", float, points),
        planner=planner, voi=voi, chooser=chooser)
