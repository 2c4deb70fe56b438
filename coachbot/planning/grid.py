"""4-connected gridworlds as :class:`TabularMDP` s, built without a Python loop over cells.

Actions are the four compass moves and ``stay``. With probability ``slip`` the move executed is
one of the other four, uniformly (the thesis's stochastic variant uses slip 0.15, i.e. the
prescribed action happens 85% of the time). A move into a wall or off the map leaves the agent
where it is. The reward of a transition is ``step_reward`` plus ``enter_reward`` of the cell
entered, when the agent actually moves into a new cell.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from coachbot.planning.mdp import TabularMDP

#: (name, d_row, d_col) per action, in action-index order.
MOVES: tuple[tuple[str, int, int], ...] = (
    ("north", -1, 0),
    ("south", 1, 0),
    ("east", 0, 1),
    ("west", 0, -1),
    ("stay", 0, 0),
)
ACTION_NAMES = tuple(name for name, _, _ in MOVES)


@dataclass(frozen=True, eq=False)
class GridMDP:
    """A gridworld MDP plus the mapping between states and cells.

    Attributes:
        mdp: The MDP over passable cells.
        cells: int array ``[S, 2]``, the (row, col) of each state, row-major.
        index: int array ``[H, W]``, the state of each cell or -1 for walls.
    """

    mdp: TabularMDP
    cells: np.ndarray
    index: np.ndarray

    def state_of(self, cell: tuple[int, int]) -> int:
        s = int(self.index[cell])
        if s < 0:
            raise ValueError(f"cell {cell!r} is a wall")
        return s

    def cell_of(self, state: int) -> tuple[int, int]:
        r, c = self.cells[state]
        return int(r), int(c)

    def cells_of(self, states) -> list[tuple[int, int]]:
        return [self.cell_of(int(s)) for s in states]

    def with_enter_rewards(self, enter_reward: np.ndarray, step_reward: float) -> "GridMDP":
        """Return the same grid and dynamics with other per-cell rewards (e.g. a believed reward)."""
        return GridMDP(self.mdp.with_rewards(_rewards(self, enter_reward, step_reward)), self.cells, self.index)


def grid_mdp(
    passable: np.ndarray,
    *,
    enter_reward: np.ndarray | None = None,
    terminal: np.ndarray | None = None,
    step_reward: float = -1.0,
    slip: float = 0.0,
    gamma: float = 0.95,
) -> GridMDP:
    """Build a gridworld MDP.

    Args:
        passable: bool ``[H, W]``; False cells are walls and get no state.
        enter_reward: float ``[H, W]`` reward for entering a cell (default 0).
        terminal: bool ``[H, W]`` absorbing cells (default none).
        step_reward: Reward of every move, e.g. -1.
        slip: Probability that another move than the chosen one is executed, in [0, 1).
        gamma: Discount factor.

    Example:
        >>> import numpy as np
        >>> g = grid_mdp(np.ones((1, 3), bool), enter_reward=np.array([[0, 0, 10.0]]),
        ...              terminal=np.array([[False, False, True]]))
        >>> g.mdp.n_states, g.mdp.n_actions
        (3, 5)
    """
    passable = np.asarray(passable, dtype=bool)
    if not 0.0 <= slip < 1.0:
        raise ValueError(f"slip must be in [0, 1), got {slip!r}")
    h, w = passable.shape
    index = np.full((h, w), -1, dtype=np.int64)
    cells = np.argwhere(passable)
    index[cells[:, 0], cells[:, 1]] = np.arange(len(cells))
    n_moves = len(MOVES)
    # Successor of every state under every executed move.
    succ = np.empty((n_moves, len(cells)), dtype=np.int64)
    for m, (_, dr, dc) in enumerate(MOVES):  # loop over the 5 moves, not over states
        r, c = cells[:, 0] + dr, cells[:, 1] + dc
        inside = (r >= 0) & (r < h) & (c >= 0) & (c < w)
        target = np.full(len(cells), -1, dtype=np.int64)
        target[inside] = index[r[inside], c[inside]]
        succ[m] = np.where(target >= 0, target, np.arange(len(cells)))
    if slip == 0.0:
        next_states = succ[:, :, None]
        probs = np.ones(next_states.shape)
    else:
        next_states = np.broadcast_to(succ.T[None, :, :], (n_moves, len(cells), n_moves)).copy()
        probs = np.full((n_moves, len(cells), n_moves), slip / (n_moves - 1))
        probs[np.arange(n_moves), :, np.arange(n_moves)] = 1.0 - slip
    term = np.zeros(len(cells), bool) if terminal is None else np.asarray(terminal, bool)[cells[:, 0], cells[:, 1]]
    idx = np.arange(len(cells))
    next_states[:, term, :] = idx[term][None, :, None]
    probs[:, term, :] = 0.0
    probs[:, term, 0] = 1.0
    skeleton = TabularMDP(next_states, probs, np.zeros(probs.shape), term, gamma, ACTION_NAMES)
    grid = GridMDP(skeleton, cells, index)
    enter = np.zeros((h, w)) if enter_reward is None else np.asarray(enter_reward, dtype=float)
    return grid.with_enter_rewards(enter, step_reward)


def _rewards(grid: GridMDP, enter_reward: np.ndarray, step_reward: float) -> np.ndarray:
    cells = grid.cells
    enter = np.asarray(enter_reward, dtype=float)[cells[:, 0], cells[:, 1]]  # per state
    ns = grid.mdp.next_states
    moved = ns != np.arange(ns.shape[1])[None, :, None]
    rewards = step_reward + np.where(moved, enter[ns], 0.0)
    rewards[:, grid.mdp.terminal, :] = 0.0
    return rewards


def open_grid(n_states: int, *, slip: float = 0.15, gamma: float = 0.95) -> GridMDP:
    """Return a square open gridworld of about ``n_states`` cells with a +100 goal in one corner.

    Used by ``coachbot bench mdp``.
    """
    side = max(2, int(round(n_states**0.5)))
    passable = np.ones((side, side), dtype=bool)
    enter = np.zeros((side, side))
    enter[0, side - 1] = 100.0
    terminal = np.zeros((side, side), dtype=bool)
    terminal[0, side - 1] = True
    return grid_mdp(passable, enter_reward=enter, terminal=terminal, step_reward=-1.0, slip=slip, gamma=gamma)
