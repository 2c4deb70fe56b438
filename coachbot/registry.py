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
        family: What the coach is, for the measures (:mod:`coachbot.evaluate.metrics`): ``spear``
            (spoken decisions are corrective updates), ``search`` (MARS recommendations and
            justifications), ``rare`` (warnings and interruptions) or ``parsec`` (skill repairs).
        world_view: ``module:Class`` of the TUI's world view widget (``coachbot.tui.world``).
        vocabulary: ``module:function`` that builds the scenario's :class:`Vocabulary` from its
            loaded domain (``build(domain)``; with ``vocabulary_needs_domain=False`` the domain may be None).
        vocabulary_needs_domain: Whether ``vocabulary`` needs the domain (else a plain vocabulary
            of directions with ``moves`` and ``free_text`` stands in when there is none).
        moves: The move parser of user turns (``grid``, ``search``, ``sudoku``; empty: none).
        free_text: The intent of a line no rule recognises (``unknown``; tabletop: ``explain``).
        avatar: Whether someone walks the world (False: Sudoku, where the coach speaks about a
            square and ``world_step`` positions are placements, not where a human stands).
        human_moves: Whether the human's actions are moves (False: tabletop, only the robot acts).
        grid: What the HTML report draws the world from: ``terrain`` (walls, exits, fires),
            ``board`` (coloured squares), ``passable`` (walls and floor) or empty (no grid).
        detonates: Targets go off when the human leaves them (minesweeper), so losses are counted.
        stochastic: The world has slips, so the studies also run it with stochastic dynamics.
        success: The ``episode_end`` outcome the studies count as a success.
        dialogues: The dialogue files (``dialogues/<name>.toml``) the session loads; ``coachbot
            doctor`` checks they are there.
        soak_turns: Typed moves the soak run (``coachbot soak``) mixes into its random turns
            (empty: directions and a few generic commands).
    """

    id: str
    title: str
    default_domain: str
    loader: str
    session: str
    conditions: tuple[str, ...]
    family: str = ""
    world_view: str = ""
    vocabulary: str = ""
    vocabulary_needs_domain: bool = True
    moves: str = ""
    free_text: str = "unknown"
    avatar: bool = True
    human_moves: bool = True
    grid: str = "passable"
    detonates: bool = False
    stochastic: bool = True
    success: str = ""
    dialogues: tuple[str, ...] = ()
    soak_turns: tuple[str, ...] = ()

    def domain_files(self) -> dict[str, Path]:
        folder = domains_dir() / self.id
        return {p.stem: p for p in sorted(folder.glob("*.toml"))}

    def default_path(self) -> Path:
        return domains_dir() / self.id / f"{self.default_domain}.toml"


#: The study conditions of the SPEAR scenarios and of the RARE games; the first is the default.
SPEAR_CONDITIONS = ("coach", "baseline", "exact", "raw", "silent")
RARE_CONDITIONS = ("justification", "control", "none")


def _spear(scenario_id: str, title: str, **entry: Any) -> Scenario:
    """A SPEAR scenario: corrective updates under the SPEAR conditions, its own dialogue file on the shared ones."""
    return Scenario(id=scenario_id, title=title, conditions=SPEAR_CONDITIONS, family="spear",
                    dialogues=("common", "spear", scenario_id), **entry)


def _search(scenario_id: str, title: str, **entry: Any) -> Scenario:
    """A search game: MARS on the search view, typed moves, and plain directions when there is no domain."""
    return Scenario(id=scenario_id, title=title, family="search", world_view="coachbot.tui.search_view:SearchWorldView",
                    vocabulary_needs_domain=False, moves="search", dialogues=("common", "spear", "search"), **entry)


def _rare(scenario_id: str, title: str, **entry: Any) -> Scenario:
    """A RARE game: warnings and interruptions under the RARE conditions."""
    return Scenario(id=scenario_id, title=title, conditions=RARE_CONDITIONS, family="rare", **entry)


SCENARIOS: dict[str, Scenario] = {s.id: s for s in (
    _spear("evacuation", "Emergency evacuation: a coach warns an evacuee who doesn't know where the fires are",
           default_domain="tutorial", loader="coachbot.sim.evacuation.building:parse_building",
           session="coachbot.scenarios.evacuation.session:EvacuationSession",
           world_view="coachbot.tui.evacuation_view:EvacuationWorldView",
           vocabulary="coachbot.dialogue.vocabulary:evacuation_vocabulary", grid="terrain", success="exit",
           soak_turns=("north", "go south", "east")),
    Scenario(
        id="tabletop",
        title="Tabletop repair (PARSEC): tell the robot what went wrong and it fixes its skill in a few yes/no questions",
        default_domain="handoff",
        loader="coachbot.sim.tabletop.domain:parse_tabletop",
        session="coachbot.scenarios.tabletop.session:TabletopSession",
        conditions=("bayes", "tree-nlp", "tree", "nlp"),
        family="parsec", world_view="coachbot.tui.tabletop_view:TabletopWorldView",
        vocabulary="coachbot.dialogue.vocabulary:tabletop_vocabulary", free_text="explain", human_moves=False,
        grid="",
        soak_turns=("You spilled it, keep the mug level", "you came too close to me", "about 40 centimetres", "-5 cm",
                    "I don't know", "blorp zzz"),
        dialogues=("common", "tabletop"),
    ),
    _search("minesweeper", "Minesweeper: defuse 4 hidden mines in a 9x5 field, guided by a drone's arrows and heatmap",
            default_domain="field_a", loader="coachbot.sim.minesweeper:parse_minefield",
            session="coachbot.scenarios.search_games.minesweeper:MinesweeperSession",
            conditions=("combined", "arrow", "heatmap"),
            vocabulary="coachbot.dialogue.vocabulary:minesweeper_vocabulary", detonates=True,
            soak_turns=("north", "south", "east", "west", "defuse", "follow", "up")),
    _search("treasure", "Treasure hunt: dig up treasures in a maze in 60 turns, with drones' paths and justifications",
            default_domain="maze", loader="coachbot.sim.treasure:parse_treasure",
            session="coachbot.scenarios.search_games.treasure:TreasureSession",
            conditions=("auto", "global_policy", "local_policy", "global_environment", "local_environment", "none"),
            vocabulary="coachbot.dialogue.vocabulary:treasure_vocabulary",
            soak_turns=("north", "south", "east", "west", "n", "s", "e", "w", "dig", "follow")),
    _rare("sudoku", "Colour Sudoku with a robot: RARE infers which rule you don't know and interrupts at staging",
          default_domain="thesis", loader="coachbot.sim.sudoku.board:parse_sudoku",
          session="coachbot.scenarios.rare_games.sudoku:SudokuSession", world_view="coachbot.tui.rare_view:SudokuWorldView",
          vocabulary="coachbot.dialogue.vocabulary:sudoku_vocabulary", moves="sudoku", avatar=False, grid="board",
          soak_turns=("stage red", "stage blue", "stage magenta", "place", "return", "what do you think the player knows?"),
          dialogues=("common", "rare", "sudoku")),
    _rare("two-rewards", "Two rewards (thesis Fig. 3.2): RARE infers which reward an agent doesn't know from its path",
          default_domain="fig32", loader="coachbot.sim.gridworld.domain:parse_two_rewards",
          session="coachbot.scenarios.rare_games.two_rewards:TwoRewardsSession",
          world_view="coachbot.tui.rare_view:TwoRewardsWorldView",
          vocabulary="coachbot.dialogue.vocabulary:two_rewards_vocabulary", moves="grid",
          soak_turns=("up", "down", "left", "right", "go up"), dialogues=("common", "rare")),
    _spear("navigation", "Navigation (SPEAR tasks 1-2): coloured cells whose rewards the agent doesn't know; bad and "
           "good updates", default_domain="red_cells", loader="coachbot.sim.navigation:parse_navigation",
           session="coachbot.scenarios.reward_tasks.navigation:NavigationSession",
           world_view="coachbot.tui.grid_task_view:NavigationWorldView",
           vocabulary="coachbot.scenarios.reward_tasks.vocabulary:navigation_vocabulary", success="goal"),
    _spear("fire-rescue", "Fire rescue (SPEAR tasks 3-4): a rescuer searching floors, told where the victims and the "
           "fires are", default_domain="three_floors", loader="coachbot.sim.fire_rescue:parse_fire_rescue",
           session="coachbot.scenarios.reward_tasks.fire_rescue:FireRescueSession",
           world_view="coachbot.tui.grid_task_view:FireRescueWorldView",
           vocabulary="coachbot.scenarios.reward_tasks.vocabulary:fire_rescue_vocabulary", success="rescued"),
    _spear("cleaning", "Tabletop cleaning (SPEAR task 5, 3.2.9): a robot that thinks everything is trash; "
           "\"don't throw away the energy drinks\"", default_domain="energy_drink",
           loader="coachbot.sim.cleaning:parse_cleaning", session="coachbot.scenarios.reward_tasks.cleaning:CleaningSession",
           world_view="coachbot.tui.cleaning_view:CleaningWorldView",
           vocabulary="coachbot.scenarios.reward_tasks.vocabulary:cleaning_vocabulary", stochastic=False,
           success="cleared"),
)}

DEFAULT_SCENARIO = "evacuation"


def load_entry(entry: str) -> Any:
    """The object a ``module:name`` string entry point names (imported now)."""
    module, _, name = entry.partition(":")
    return getattr(importlib.import_module(module), name)


_load = load_entry


def spec(scenario_id: str) -> Scenario | None:
    """The registry entry of ``scenario_id`` (None for an id not registered, e.g. an old log's)."""
    return SCENARIOS.get(scenario_id)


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
