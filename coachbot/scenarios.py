"""The scenario registry: plain entries with string entry points, so nothing heavy loads until used.

A scenario id (``evacuation``) names a folder of domain files under ``domains/``, a default file
in it, and the session class that runs it. ``coachbot play`` accepts an id, ``id:name`` for another
file of that scenario (``evacuation:office``), or a path to a domain ``.toml`` file whose
``[scenario] id`` says which scenario it belongs to.
"""

from __future__ import annotations

import importlib
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from coachbot.errors import DomainError, UnknownScenario, read_text
from coachbot.paths import domains_dir, where


@dataclass(frozen=True)
class Scenario:
    """A registry entry.

    Attributes:
        id: The scenario id used on the command line and in logs.
        title: One line for pickers and ``coachbot scenarios``.
        default_domain: File stem of the default domain in ``domains/<id>/``.
        loader: ``module:function`` that turns (text, path) into a domain object.
        session: ``module:Class`` of the session; called as ``Class(domain, seed=, condition=)``.
        conditions: The conditions the session accepts; the first is the default.
    """

    id: str
    title: str
    default_domain: str
    loader: str
    session: str
    conditions: tuple[str, ...]

    def domain_files(self) -> dict[str, Path]:
        folder = domains_dir() / self.id
        return {p.stem: p for p in sorted(folder.glob("*.toml"))}

    def default_path(self) -> Path:
        return domains_dir() / self.id / f"{self.default_domain}.toml"


SCENARIOS: dict[str, Scenario] = {
    "evacuation": Scenario(
        id="evacuation",
        title="Emergency evacuation: a coach warns an evacuee who doesn't know where the fires are",
        default_domain="tutorial",
        loader="coachbot.sim.evacuation.building:parse_building",
        session="coachbot.session.evacuation:EvacuationSession",
        conditions=("coach", "baseline", "exact", "raw", "silent"),
    ),
    "tabletop": Scenario(
        id="tabletop",
        title="Tabletop repair (PARSEC): tell the robot what went wrong and it fixes its skill in a few yes/no questions",
        default_domain="handoff",
        loader="coachbot.sim.tabletop.domain:parse_tabletop",
        session="coachbot.session.tabletop:TabletopSession",
        conditions=("tree-nlp", "tree", "nlp"),
    ),
    "minesweeper": Scenario(
        id="minesweeper",
        title="Minesweeper: defuse 4 hidden mines in a 9x5 field, guided by a drone's arrows and heatmap",
        default_domain="field_a",
        loader="coachbot.sim.minesweeper:parse_minefield",
        session="coachbot.session.minesweeper:MinesweeperSession",
        conditions=("combined", "arrow", "heatmap"),
    ),
    "treasure": Scenario(
        id="treasure",
        title="Treasure hunt: dig up treasures in a maze in 60 turns, with drones' paths and justifications",
        default_domain="maze",
        loader="coachbot.sim.treasure:parse_treasure",
        session="coachbot.session.treasure:TreasureSession",
        conditions=("auto", "global_policy", "local_policy", "global_environment", "local_environment", "none"),
    ),
    "sudoku": Scenario(
        id="sudoku",
        title="Colour Sudoku with a robot: RARE infers which rule you don't know and interrupts at staging",
        default_domain="thesis",
        loader="coachbot.sim.sudoku.board:parse_sudoku",
        session="coachbot.session.sudoku:SudokuSession",
        conditions=("justification", "control", "none"),
    ),
    "two-rewards": Scenario(
        id="two-rewards",
        title="Two rewards (thesis Fig. 3.2): RARE infers which reward an agent doesn't know from its path",
        default_domain="fig32",
        loader="coachbot.sim.gridworld.domain:parse_two_rewards",
        session="coachbot.session.two_rewards:TwoRewardsSession",
        conditions=("justification", "control", "none"),
    ),
    "navigation": Scenario(
        id="navigation",
        title="Navigation (SPEAR tasks 1-2): coloured cells whose rewards the agent doesn't know; bad and good updates",
        default_domain="red_cells",
        loader="coachbot.sim.navigation:parse_navigation",
        session="coachbot.session.navigation:NavigationSession",
        conditions=("coach", "baseline", "exact", "raw", "silent"),
    ),
    "fire-rescue": Scenario(
        id="fire-rescue",
        title="Fire rescue (SPEAR tasks 3-4): a rescuer searching floors, told where the victims and the fires are",
        default_domain="three_floors",
        loader="coachbot.sim.fire_rescue:parse_fire_rescue",
        session="coachbot.session.fire_rescue:FireRescueSession",
        conditions=("coach", "baseline", "exact", "raw", "silent"),
    ),
    "cleaning": Scenario(
        id="cleaning",
        title="Tabletop cleaning (SPEAR task 5, 3.2.9): a robot that thinks everything is trash; \"don't throw away the energy drinks\"",
        default_domain="energy_drink",
        loader="coachbot.sim.cleaning:parse_cleaning",
        session="coachbot.session.cleaning:CleaningSession",
        conditions=("coach", "baseline", "exact", "raw", "silent"),
    ),
}

DEFAULT_SCENARIO = "evacuation"


def _load(entry: str) -> Any:
    module, _, name = entry.partition(":")
    return getattr(importlib.import_module(module), name)


def resolve(target: str) -> tuple[Scenario, Path]:
    """Return the scenario and domain file for ``target``: an id, ``id:name`` or a path.

    Raises:
        UnknownScenario: Not an id, and not an existing file.
        DomainError: A file whose ``[scenario] id`` is missing or unknown.
    """
    path = Path(target)
    if target.endswith(".toml") or path.is_file():
        if not path.is_file():
            raise DomainError(path, f"domain file not found{where(path)}")
        return _scenario_of_file(path), path
    sid, _, name = target.partition(":")
    scenario = SCENARIOS.get(sid)
    if scenario is None:
        raise UnknownScenario(target, sorted(SCENARIOS))
    if not name:
        path = scenario.default_path()
        if not path.is_file():
            raise DomainError(path, f"the {sid} scenario's default domain file is missing{where(path)}")
        return scenario, path
    files = scenario.domain_files()
    if name not in files:
        raise UnknownScenario(target, [f"{sid}:{n}" for n in files])
    return scenario, files[name]


def _scenario_of_file(path: Path) -> Scenario:
    text = read_text(path)
    try:
        sid = tomllib.loads(text).get("scenario", {}).get("id")
    except tomllib.TOMLDecodeError as exc:
        raise DomainError(path, f"not valid TOML: {exc}", line=getattr(exc, "lineno", None)) from exc
    if sid not in SCENARIOS:
        raise DomainError(path, f"[scenario] id must be one of {sorted(SCENARIOS)}, got {sid!r}", key="scenario.id")
    return SCENARIOS[sid]


def load_domain(scenario: Scenario, text: str, path: str) -> Any:
    """Parse a domain file's text with the scenario's loader (raises :class:`DomainError`)."""
    return _load(scenario.loader)(text, path)


def create_session(scenario: Scenario, domain: Any, *, seed: int, condition: str | None = None):
    """Instantiate the scenario's session class."""
    cls = _load(scenario.session)
    return cls(domain, seed=seed, condition=condition or scenario.conditions[0])


def open_scenario(target: str, *, seed: int, condition: str | None = None):
    """Resolve ``target``, load its domain file and return a new (not yet started) session."""
    scenario, path = resolve(target)
    domain = load_domain(scenario, read_text(path), str(path))
    return create_session(scenario, domain, seed=seed, condition=condition)
