"""Search maps: a grid of traversable cells as a graph, plus map and maze generators.

A :class:`SearchMap` numbers the traversable cells row-major (its *states*) and keeps, for each
of the four compass moves, the successor of every state (a move into a wall stays put), the
4-connected adjacency as CSR arrays (for METIS and breadth-first search) and helpers for
distances. Nothing here loops over cells in Python except the two generators' carving loops.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import breadth_first_order, connected_components, dijkstra

#: The four moves, in action-index order, as (name, d_row, d_col).
MOVES: tuple[tuple[str, int, int], ...] = (("north", -1, 0), ("south", 1, 0), ("east", 0, 1), ("west", 0, -1))
MOVE_NAMES = tuple(m[0] for m in MOVES)


@dataclass(frozen=True, eq=False)
class SearchMap:
    """Traversable cells of a grid as states.

    Attributes:
        passable: bool ``[H, W]``.
        cells: int ``[S, 2]`` (row, col) of each state.
        index: int ``[H, W]`` state of each cell, -1 for walls.
        succ: int ``[4, S]`` successor of each state under each move (itself when blocked).
    """

    passable: np.ndarray
    cells: np.ndarray = field(init=False)
    index: np.ndarray = field(init=False)
    succ: np.ndarray = field(init=False)
    adjacency: sp.csr_matrix = field(init=False, repr=False)

    def __post_init__(self) -> None:
        passable = np.asarray(self.passable, dtype=bool)
        h, w = passable.shape
        cells = np.argwhere(passable)
        index = np.full((h, w), -1, dtype=np.int64)
        index[cells[:, 0], cells[:, 1]] = np.arange(len(cells))
        succ = np.empty((len(MOVES), len(cells)), dtype=np.int64)
        for m, (_, dr, dc) in enumerate(MOVES):  # four moves, not a loop over cells
            r, c = cells[:, 0] + dr, cells[:, 1] + dc
            inside = (r >= 0) & (r < h) & (c >= 0) & (c < w)
            target = np.full(len(cells), -1, dtype=np.int64)
            target[inside] = index[r[inside], c[inside]]
            succ[m] = np.where(target >= 0, target, np.arange(len(cells)))
        rows = np.repeat(np.arange(len(cells)), len(MOVES))
        cols = succ.T.ravel()
        keep = rows != cols
        adj = sp.csr_matrix((np.ones(int(keep.sum())), (rows[keep], cols[keep])), shape=(len(cells), len(cells)))
        object.__setattr__(self, "passable", passable)
        object.__setattr__(self, "cells", cells)
        object.__setattr__(self, "index", index)
        object.__setattr__(self, "succ", succ)
        object.__setattr__(self, "adjacency", adj)

    @property
    def n_states(self) -> int:
        return int(len(self.cells))

    @property
    def shape(self) -> tuple[int, int]:
        return tuple(self.passable.shape)  # type: ignore[return-value]

    def state_of(self, cell) -> int:
        r, c = int(cell[0]), int(cell[1])
        h, w = self.shape
        s = int(self.index[r, c]) if 0 <= r < h and 0 <= c < w else -1
        if s < 0:
            raise ValueError(f"cell {(r, c)!r} is not traversable")
        return s

    def cell_of(self, state: int) -> tuple[int, int]:
        r, c = self.cells[int(state)]
        return int(r), int(c)

    def grid_values(self, values: np.ndarray, fill: float = np.nan) -> np.ndarray:
        """Scatter per-state ``values`` into an ``[H, W]`` array (walls get ``fill``)."""
        out = np.full(self.shape, fill, dtype=float)
        out[self.cells[:, 0], self.cells[:, 1]] = values
        return out

    def hops(self, source: int, limit: int | None = None) -> np.ndarray:
        """Breadth-first hop counts from ``source`` to every state (inf where unreachable or beyond ``limit``)."""
        d = dijkstra(self.adjacency, unweighted=True, indices=int(source), limit=np.inf if limit is None else limit)
        return np.asarray(d, dtype=float)

    def hops_tree(self, source: int, limit: int | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Hop counts and predecessors (-9999: none) from ``source``, within ``limit`` hops."""
        d, pred = dijkstra(self.adjacency, unweighted=True, indices=int(source), return_predecessors=True,
                           limit=np.inf if limit is None else limit)
        return np.asarray(d, dtype=float), np.asarray(pred, dtype=np.int64)

    def bfs_tree(self, source: int) -> tuple[np.ndarray, np.ndarray]:
        """Return (order, predecessors) of a breadth-first search from ``source`` (-9999: unreached)."""
        order, pred = breadth_first_order(self.adjacency, int(source), directed=False, return_predecessors=True)
        return order, pred

    def path_to(self, source: int, target: int, pred: np.ndarray | None = None) -> list[int]:
        """A shortest path of states from ``source`` to ``target`` (both included); [] if unreachable."""
        if pred is None:
            _, pred = self.bfs_tree(source)
        path = [int(target)]
        while path[-1] != source:
            p = int(pred[path[-1]])
            if p < 0:
                return []
            path.append(p)
        return path[::-1]

    def move_between(self, a: int, b: int) -> int:
        """The move index that takes state ``a`` to the adjacent state ``b``."""
        for m in range(len(MOVES)):
            if int(self.succ[m, a]) == int(b):
                return m
        raise ValueError(f"states {a} and {b} are not adjacent")

    def euclid(self, source: int, states: np.ndarray | None = None) -> np.ndarray:
        """Euclidean distance in cells from ``source`` to ``states`` (default: all)."""
        cells = self.cells if states is None else self.cells[np.asarray(states, dtype=np.int64)]
        d = cells - self.cells[int(source)]
        return np.sqrt((d.astype(float) ** 2).sum(axis=1))

    def components(self) -> np.ndarray:
        """Connected-component label of each state."""
        return connected_components(self.adjacency, directed=False)[1]


def largest_component(passable: np.ndarray) -> np.ndarray:
    """Keep only the largest 4-connected component of ``passable`` (so every state is reachable)."""
    m = SearchMap(passable)
    if m.n_states == 0:
        return np.asarray(passable, bool)
    labels = m.components()
    biggest = np.bincount(labels).argmax()
    out = np.zeros(m.shape, dtype=bool)
    keep = m.cells[labels == biggest]
    out[keep[:, 0], keep[:, 1]] = True
    return out


def generate_map(n_states: int, rng: np.random.Generator, *, obstacles: float = 0.25) -> np.ndarray:
    """A random open map with about ``n_states`` connected traversable cells.

    Rectangular obstacles (buildings, rubble) cover about ``obstacles`` of a square grid, sized so
    that the largest connected component has close to ``n_states`` cells.

    Example:
        >>> import numpy as np
        >>> p = generate_map(1000, np.random.default_rng(0))
        >>> 900 <= int(p.sum()) <= 1100
        True
    """
    scale = 1.0 / (1.0 - obstacles)
    grid = np.ones((1, 1), dtype=bool)
    for _ in range(3):  # re-size once or twice from the count actually obtained
        side = max(4, int(np.ceil(np.sqrt(n_states * scale))))
        grid = _obstacle_map(side, obstacles, rng)
        got = int(grid.sum())
        if abs(got - n_states) <= 0.03 * n_states:
            break
        scale *= n_states / max(got, 1) * (side * side) / (side * side)
        scale = max(scale, 1.0)
    return grid


def _obstacle_map(side: int, obstacles: float, rng: np.random.Generator) -> np.ndarray:
    grid = np.ones((side, side), dtype=bool)
    target_blocked = int(obstacles * side * side)
    blocked = 0
    big = max(3, side // 12)
    while blocked < target_blocked:
        h, w = int(rng.integers(2, big)), int(rng.integers(2, big))
        r, c = int(rng.integers(0, side - h + 1)), int(rng.integers(0, side - w + 1))
        blocked += int(grid[r:r + h, c:c + w].sum())
        grid[r:r + h, c:c + w] = False
    return largest_component(grid)


def generate_maze(height: int, width: int, rng: np.random.Generator, *, loops: float = 0.15) -> np.ndarray:
    """A maze on ``height x width`` cells: corridors one cell wide, with extra openings for loops.

    Cells at even (row, col) are rooms joined by a randomised depth-first search; ``loops`` is the
    fraction of remaining walls between rooms knocked down so the maze has more than one route.
    """
    grid = np.zeros((height, width), dtype=bool)
    rooms = [(r, c) for r in range(0, height, 2) for c in range(0, width, 2)]
    start = rooms[int(rng.integers(len(rooms)))]
    grid[start] = True
    stack = [start]
    seen = {start}
    while stack:
        r, c = stack[-1]
        nbrs = [(r + dr, c + dc) for dr, dc in ((2, 0), (-2, 0), (0, 2), (0, -2))
                if 0 <= r + dr < height and 0 <= c + dc < width and (r + dr, c + dc) not in seen]
        if not nbrs:
            stack.pop()
            continue
        nr, nc = nbrs[int(rng.integers(len(nbrs)))]
        grid[(r + nr) // 2, (c + nc) // 2] = True
        grid[nr, nc] = True
        seen.add((nr, nc))
        stack.append((nr, nc))
    walls = [(r, c) for r in range(height) for c in range(width) if not grid[r, c]
             and ((r % 2 == 1 and c % 2 == 0 and r + 1 < height) or (r % 2 == 0 and c % 2 == 1 and c + 1 < width))]
    for i in rng.permutation(len(walls))[: int(loops * len(walls))]:
        grid[walls[int(i)]] = True
    return largest_component(grid)
