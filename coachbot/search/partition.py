"""Regions of a search map by graph partition (METIS through ``pymetis``), for H-MARS (5.7).

The map's traversable cells are the nodes of a graph with edges between 4-adjacent cells; METIS
cuts it into ``k`` parts of near-equal size with few cut edges, so each part is a compact
region. For a two-level hierarchy the thesis takes ``k`` near the square root of the state count:
each phase then plans over about the same number of states, which minimises the combined cost.
METIS is asked for contiguous parts; if the map's graph is not connected (METIS then refuses
``contig``) it partitions without that option, and any part that came out in pieces is split
into its connected pieces, so every region is contiguous and every state is in exactly one.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from coachbot.search.grid import SearchMap


@dataclass(frozen=True, eq=False)
class Regions:
    """A partition of a map's states.

    Attributes:
        labels: Region of each state, ``0..n-1``.
        n: Number of regions.
        sizes: States per region.
        states: ``states[r]`` are the states of region ``r`` (sorted).
    """

    labels: np.ndarray
    n: int
    sizes: np.ndarray
    states: tuple[np.ndarray, ...]

    def sums(self, values: np.ndarray) -> np.ndarray:
        """Sum of per-state ``values`` over each region."""
        return np.bincount(self.labels, weights=values, minlength=self.n)

    def min_per_region(self, values: np.ndarray) -> np.ndarray:
        """Minimum of per-state ``values`` in each region (one ``reduceat`` over the states sorted by region)."""
        return self._reduce(np.minimum, values)

    def max_per_region(self, values: np.ndarray) -> np.ndarray:
        """Maximum of per-state ``values`` in each region."""
        return self._reduce(np.maximum, values)

    def _reduce(self, ufunc: np.ufunc, values: np.ndarray) -> np.ndarray:
        order = np.concatenate(self.states)
        starts = np.concatenate([[0], np.cumsum(self.sizes)[:-1]])
        return ufunc.reduceat(np.asarray(values, dtype=float)[order], starts)


def default_parts(n_states: int, levels: int = 2) -> int:
    """About the ``levels``-th root of the state count (at least 1)."""
    return max(1, int(round(n_states ** (1.0 / levels))))


def partition(m: SearchMap, parts: int, *, seed: int = 0) -> Regions:
    """Partition the map's states into about ``parts`` contiguous regions with METIS.

    Example:
        >>> import numpy as np
        >>> from coachbot.search.grid import SearchMap
        >>> r = partition(SearchMap(np.ones((10, 10), bool)), 4)
        >>> r.n, int(r.sizes.sum())
        (4, 100)
    """
    import pymetis  # imported here: only H-MARS needs it

    n = m.n_states
    if parts <= 1 or n <= parts:
        labels = np.zeros(n, dtype=np.int64) if parts <= 1 else np.arange(n, dtype=np.int64)
        return _regions(labels)
    adj = m.adjacency
    options = pymetis.Options(seed=seed, contig=True)
    n_comp = connected_components(adj, directed=False)[0]
    if n_comp > 1:
        options = pymetis.Options(seed=seed)
    csr = pymetis.CSRAdjacency(adj.indptr.astype(np.int64), adj.indices.astype(np.int64)) \
        if hasattr(pymetis, "CSRAdjacency") else None
    if csr is not None:
        _, part = pymetis.part_graph(parts, adjacency=csr, options=options)
    else:  # older pymetis
        _, part = pymetis.part_graph(parts, xadj=adj.indptr, adjncy=adj.indices, options=options)
    labels = np.asarray(part, dtype=np.int64)
    return _regions(_split_disconnected(adj, labels))


def _split_disconnected(adj: sp.csr_matrix, labels: np.ndarray) -> np.ndarray:
    """Relabel so that every region is connected: keep only edges inside a region, label its components."""
    coo = adj.tocoo()
    same = labels[coo.row] == labels[coo.col]
    inner = sp.csr_matrix((np.ones(int(same.sum())), (coo.row[same], coo.col[same])), shape=adj.shape)
    _, comp = connected_components(inner, directed=False)
    return comp.astype(np.int64)


def _regions(labels: np.ndarray) -> Regions:
    _, labels = np.unique(labels, return_inverse=True)
    n = int(labels.max()) + 1 if len(labels) else 0
    order = np.argsort(labels, kind="stable")
    sizes = np.bincount(labels, minlength=n)
    states = tuple(np.split(order, np.cumsum(sizes)[:-1]))
    return Regions(labels, n, sizes, states)
