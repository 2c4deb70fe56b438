"""Navigation with coloured cells (thesis 3.2.6.3, tasks 1-2): the domain format, its world and predicates.

An agent crosses a gridworld from its start to a goal by the cheapest path. Some cells are
coloured, and some colours carry a reward the agent doesn't know: entering a red cell may cost 10,
a blue region may be a better goal than the one it knows. The coach tells it with SPEAR, negatively
("There's a bad reward in the red cells") or positively ("There's a good reward in the blue
cells"). The format is documented at the top of ``domains/navigation/red_cells.toml``.

Predicates: each colour ("the red cells"), the halves and quarters of the grid, its top, middle
and bottom rows and its west, middle and east columns, and their pairwise intersections ("the part
of the red cells in the top rows").
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np

from coachbot.errors import read_text
from coachbot.explain.phrasing import Phrasebook, phrase
from coachbot.explain.predicates import Predicate, PredicateSet, from_columns, with_composites
from coachbot.sim.domain_file import DomainFile, SpearTask, parse_coach, parse_dynamics, parse_scenario
from coachbot.sim.grid_task import Cell, GridBeliefWorld, OnTerrain, RewardMaps, side_predicates
from coachbot.sim.reward_belief import Told

SCENARIO_ID = "navigation"
WALL, FLOOR, START, GOAL = "#", ".", "S", "G"
#: Largest intersection of base predicates offered to SPEAR-IP.
COMPOSITE_SIZE = 2


@dataclass(frozen=True)
class Colour:
    """A colour of cells: its map letter, its word, its true entry reward, and what the agent knows."""

    key: str
    name: str
    reward: float
    ends: bool
    known: bool
    cells: tuple[Cell, ...]


@dataclass(frozen=True, eq=False)
class NavigationDomain(SpearTask, OnTerrain):
    """A validated navigation domain file (see :func:`parse_navigation`)."""

    terrain: tuple[str, ...]
    start: Cell
    goals: tuple[Cell, ...]
    colours: tuple[Colour, ...]
    goal_reward: float
    step_reward: float

    def colour_at(self, cell: Cell) -> Colour | None:
        ch = self.terrain[cell[0]][cell[1]]
        return next((c for c in self.colours if c.key == ch), None)


def parse_navigation(text: str, path: str = "<string>") -> NavigationDomain:
    """Parse and validate a navigation domain file; raise :class:`~coachbot.errors.DomainError` on any problem."""
    doc = DomainFile(text, path)
    doc.top({"scenario", "map", "colours", "rewards", "dynamics", "coach", "agent"})
    text_fields = parse_scenario(doc, SCENARIO_ID)
    m = doc.section("map", {"terrain"})
    rows = m.rows("terrain")
    colour_tables = doc.tables("colours", required=False)
    for key in colour_tables:
        if len(key) != 1 or not key.islower() or not key.isalpha():
            doc.fail(f"colours.{key}", f"a colour's key must be one lower-case letter (its map character), got {key!r}")
    starts, goals = [], []
    for r, row in enumerate(rows):
        for c, ch in enumerate(row):
            if ch == START:
                starts.append((r, c))
            elif ch == GOAL:
                goals.append((r, c))
            elif ch not in (WALL, FLOOR) and ch not in colour_tables:
                m.fail_row("terrain", r, f"unknown map character {ch!r} at row {r}, column {c}; expected '#' wall, "
                           f"'.' floor, 'S' start, 'G' goal or a colour letter from [colours.<letter>] "
                           f"(defined: {sorted(colour_tables) or 'none'})")
    if len(starts) != 1:
        m.fail("terrain", f"the map needs exactly one 'S' (the start), found {len(starts)}")
    colours = []
    for key, _table in colour_tables.items():
        sec = doc.section(f"colours.{key}", {"name", "reward", "ends", "known"})
        cells = tuple((r, c) for r, row in enumerate(rows) for c, ch in enumerate(row) if ch == key)
        if not cells:
            sec.fail("name", f"colour {key!r} is defined but no map cell has the letter {key!r}")
        colours.append(Colour(key, sec.string("name"), sec.number("reward"), sec.boolean("ends", False),
                              sec.boolean("known", False), cells))
    names = [c.name for c in colours]
    if len(set(names)) != len(names):
        doc.fail("colours", f"two colours share a name: {sorted(n for n in names if names.count(n) > 1)[0]!r}")
    rw = doc.section("rewards", {"goal", "step"}, required=False)
    goal_reward, step_reward = rw.number("goal", 100.0), rw.number("step", -1.0, high=0.0)
    ends = set(goals) | {cell for c in colours if c.ends for cell in c.cells}
    if not ends:
        m.fail("terrain", "the map needs a goal: at least one 'G', or a colour with ends = true")
    if not _reachable(rows, starts[0], ends):
        m.fail("terrain", f"no goal can be reached from the start {starts[0]} (walls cut it off)")
    ag = doc.section("agent", {"told_bad", "told_good", "told_bad_ends", "told_good_ends"}, required=False)
    told_bad = Told(ag.number("told_bad", -10.0, high=0.0, high_open=True), ag.boolean("told_bad_ends", False))
    told_good = Told(ag.number("told_good", goal_reward if goal_reward > 0 else 10.0, low=0.0, low_open=True),
                     ag.boolean("told_good_ends", True))
    return NavigationDomain(**text_fields, dynamics=parse_dynamics(doc, max_steps=100),
                            coach=parse_coach(doc, default_updates=("negative", "positive")), told_bad=told_bad,
                            told_good=told_good, terrain=rows, start=starts[0], goals=tuple(goals),
                            colours=tuple(colours), goal_reward=goal_reward, step_reward=step_reward)


def load_navigation(path) -> NavigationDomain:
    from pathlib import Path

    p = Path(path)
    return parse_navigation(read_text(p), str(p))


def _reachable(rows, start: Cell, targets: set[Cell]) -> bool:
    seen, queue = {start}, deque([start])
    while queue:
        r, c = queue.popleft()
        if (r, c) in targets:
            return True
        for nr, nc in ((r - 1, c), (r + 1, c), (r, c + 1), (r, c - 1)):
            if 0 <= nr < len(rows) and 0 <= nc < len(rows[0]) and rows[nr][nc] != WALL and (nr, nc) not in seen:
                seen.add((nr, nc))
                queue.append((nr, nc))
    return False


def navigation_world(domain: NavigationDomain) -> GridBeliefWorld:
    """The domain as a SPEAR world: true colour rewards, and the agent's prior (only G and known colours)."""
    maps = RewardMaps(domain.terrain, WALL)
    for cell in domain.goals:
        maps.true_enter[cell] = maps.prior_enter[cell] = domain.goal_reward
        maps.true_end[cell] = maps.prior_end[cell] = True
    for colour in domain.colours:
        for cell in colour.cells:
            maps.true_enter[cell], maps.true_end[cell] = colour.reward, colour.ends
            if colour.known:
                maps.prior_enter[cell], maps.prior_end[cell] = colour.reward, colour.ends
    return maps.world(domain)


def navigation_predicates(domain: NavigationDomain, world: GridBeliefWorld, templates: Phrasebook) -> PredicateSet:
    """Colours, halves, quarters, row and column thirds, and their pairwise intersections.

    ``templates`` must hold ``dialogues/navigation.toml`` (and ``spear.toml`` for the joiners).

    Example:
        >>> from coachbot.dialogue.templates import load_templates
        >>> from coachbot.paths import domains_dir
        >>> d = load_navigation(domains_dir() / "navigation" / "red_cells.toml")
        >>> ps = navigation_predicates(d, navigation_world(d), load_templates("spear", "navigation"))
        >>> ps.predicates[ps.index("colour:red")].phrase
        'the red cells'
    """
    grid = world.grid
    preds: list[Predicate] = []
    cols: list[np.ndarray] = []
    for colour in domain.colours:
        preds.append(Predicate(f"colour:{colour.name}", phrase("navigation_colour", templates, colour=colour.name),
                               kind="area"))
        cols.append(np.array(sorted(grid.state_of(c) for c in colour.cells), dtype=np.int64))

    def band(axis: str, which: str) -> str:
        return phrase(f"navigation_band_{axis}", templates, which=which)

    block = [(0, domain.height - 1, 0, domain.width - 1)]
    for pred, states in side_predicates(grid.cells, np.zeros(len(grid.cells), dtype=int), block,
                                        place=phrase("navigation_place", templates), bands=band, templates=templates):
        preds.append(pred)
        cols.append(states)
    return with_composites(from_columns(preds, cols, len(grid.cells)), COMPOSITE_SIZE, templates=templates)
