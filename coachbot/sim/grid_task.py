"""Gridworlds whose agent is wrong about the rewards of some cells, and their compass predicates.

:class:`GridBeliefWorld` is a :class:`~coachbot.sim.reward_belief.BeliefWorld` over the passable
cells of a map (navigation, fire rescue): entering a cell pays its entry reward plus the step reward,
some cells end the episode, and a believed world only changes those rewards.

:func:`side_predicates` gives the halves, quarters and (optionally) row and column thirds of one or
more rectangular blocks of a map ("the north half of the grid"; for floors drawn side by side, "the
east half of each floor"), with ids ``half:north``, ``quadrant:north-east``, ``band:rows-top`` so the
composite phrasing of :mod:`coachbot.explain.phrasing` reads "the north half of the second floor".

Example:
    >>> import numpy as np
    >>> from coachbot.explain.phrasing import Words
    >>> cells = np.argwhere(np.ones((4, 6), bool))
    >>> words = Words({"spear_half": "the {side} half of {place}", "spear_quarter": "the {side} quarter of {place}"})
    >>> preds = side_predicates(cells, np.zeros(len(cells), int), [(0, 3, 0, 5)], place="the grid", templates=words)
    >>> [(p.id, len(s)) for p, s in preds][:2]
    [('half:north', 12), ('half:south', 12)]
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Protocol

import numpy as np

from coachbot.explain.phrasing import Phrasebook, phrase
from coachbot.explain.predicates import Predicate
from coachbot.planning import GridMDP, TabularMDP, grid_mdp
from coachbot.sim.reward_belief import BeliefWorld, Told

if TYPE_CHECKING:  # pragma: no cover
    from coachbot.sim.domain_file import Dynamics

Cell = tuple[int, int]
Block = tuple[int, int, int, int]  # first row, last row, first column, last column (inclusive)
BANDS = ("top", "middle", "bottom")
COLUMN_BANDS = ("west", "middle", "east")


class GridBeliefWorld(BeliefWorld):
    """A map's passable cells as a SPEAR world; rewards and terminals given per cell (``[H, W]`` arrays)."""

    def __init__(self, passable, *, true_enter, true_terminal, prior_enter, prior_terminal, told_bad: Told,
                 told_good: Told, step: float, slip: float, gamma: float):
        self.passable = np.asarray(passable, dtype=bool)
        self.step_reward, self.slip, self.gamma = float(step), float(slip), float(gamma)
        self.grid: GridMDP = grid_mdp(self.passable, step_reward=step, slip=slip, gamma=gamma)
        rc = self.grid.cells

        def per_state(a):
            return np.asarray(a)[rc[:, 0], rc[:, 1]]

        super().__init__(per_state(true_enter), per_state(true_terminal), per_state(prior_enter),
                         per_state(prior_terminal), told_bad=told_bad, told_good=told_good)

    def _mdp(self, enter: np.ndarray, terminal: np.ndarray) -> TabularMDP:
        rc = self.grid.cells
        e = np.zeros(self.passable.shape)
        t = np.zeros(self.passable.shape, dtype=bool)
        e[rc[:, 0], rc[:, 1]] = enter
        t[rc[:, 0], rc[:, 1]] = terminal
        return grid_mdp(self.passable, enter_reward=e, terminal=t, step_reward=self.step_reward, slip=self.slip,
                        gamma=self.gamma).mdp

    def cell(self, state: int) -> Cell:
        return self.grid.cell_of(int(state))

    def state(self, cell: Cell) -> int:
        return self.grid.state_of(tuple(cell))

    def cells(self, states) -> list[Cell]:
        return [self.cell(s) for s in states]


class OnTerrain:
    """A domain drawn as equal-length rows of map characters: its ``terrain``, and the map's size."""

    terrain: tuple[str, ...]

    @property
    def height(self) -> int:
        return len(self.terrain)

    @property
    def width(self) -> int:
        return len(self.terrain[0])


class GridTask(Protocol):
    """What a grid task's domain says about its world beyond the cells' rewards (navigation, fire rescue)."""

    @property
    def dynamics(self) -> Dynamics: ...

    @property
    def told_bad(self) -> Told: ...

    @property
    def told_good(self) -> Told: ...

    @property
    def step_reward(self) -> float: ...


class RewardMaps:
    """The entry reward and episode end of every cell of a map (``[H, W]`` arrays, all 0 and False to
    start), true and as the agent first believes them; filled in by the task, then made a world."""

    def __init__(self, terrain: Sequence[str], wall: str):
        self.passable = np.array([[ch != wall for ch in row] for row in terrain])
        shape = self.passable.shape
        self.true_enter, self.true_end = np.zeros(shape), np.zeros(shape, dtype=bool)
        self.prior_enter, self.prior_end = np.zeros(shape), np.zeros(shape, dtype=bool)

    def world(self, domain: GridTask) -> GridBeliefWorld:
        d = domain.dynamics
        return GridBeliefWorld(self.passable, true_enter=self.true_enter, true_terminal=self.true_end,
                               prior_enter=self.prior_enter, prior_terminal=self.prior_end, told_bad=domain.told_bad,
                               told_good=domain.told_good, step=domain.step_reward, slip=d.slip, gamma=d.gamma)


def side_predicates(cells: np.ndarray, block_of: np.ndarray, blocks: Sequence[Block], *, place: str,
                    bands: Callable[[str, str], str] | None = None,
                    templates: Phrasebook) -> list[tuple[Predicate, np.ndarray]]:
    """Halves, quarters and optionally row/column thirds of each block, united over the blocks.

    Args:
        cells: int ``[S, 2]``, each state's (row, col).
        block_of: int ``[S]``, the block of each state (-1: in none, e.g. stairs between floors).
        blocks: Each block's inclusive (row0, row1, col0, col1).
        place: How the blocks are named after "the north half of" ("the grid", "each floor").
        bands: ``bands(axis, which)`` -> phrase for row (``axis="rows"``, which in :data:`BANDS`) and
            column (``"cols"``, which in :data:`COLUMN_BANDS`) thirds; None leaves them out.
        templates: SPEAR's phrases (``spear_half``, ``spear_quarter`` of ``dialogues/spear.toml``).

    Returns:
        ``(predicate, states)`` pairs, empty ones left out. North is the rows ``r`` with
        ``2 (r - row0) < height`` of the block, as for buildings; thirds split at ``height / 3``.
    """
    cells = np.asarray(cells)
    block_of = np.asarray(block_of)
    inside = block_of >= 0
    b = np.where(inside, block_of, 0)
    box = np.asarray(blocks, dtype=np.int64).reshape(-1, 4)
    rel_r, rel_c = cells[:, 0] - box[b, 0], cells[:, 1] - box[b, 2]
    height, width = box[b, 1] - box[b, 0] + 1, box[b, 3] - box[b, 2] + 1
    north, west = inside & (2 * rel_r < height), inside & (2 * rel_c < width)
    sides = {"north": north, "south": inside & ~north, "east": inside & ~west, "west": west}
    out: list[tuple[Predicate, np.ndarray]] = []

    def add(pred: Predicate, mask: np.ndarray) -> None:
        states = np.flatnonzero(mask)
        if len(states):
            out.append((pred, states))

    for side, mask in sides.items():
        add(Predicate(f"half:{side}", phrase("spear_half", templates, side=side, place=place), kind="half"), mask)
    for v, h in itertools.product(("north", "south"), ("east", "west")):
        side = f"{v}-{h}"
        add(Predicate(f"quadrant:{side}", phrase("spear_quarter", templates, side=side, place=place),
                      kind="quadrant"), sides[v] & sides[h])
    if bands is not None:
        third_r, third_c = np.minimum(3 * rel_r // height, 2), np.minimum(3 * rel_c // width, 2)
        for i, which in enumerate(BANDS):
            add(Predicate(f"band:rows-{which}", bands("rows", which), kind="area"), inside & (third_r == i))
        for i, which in enumerate(COLUMN_BANDS):
            add(Predicate(f"band:cols-{which}", bands("cols", which), kind="area"), inside & (third_c == i))
    return out
