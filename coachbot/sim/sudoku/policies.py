"""What each comprehension hypothesis would do in the colour Sudoku: Q-values and Boltzmann policies.

A decision is "which colour to stage in my next cell". Hypothesis h scores colour x by the
reward factors it knows (thesis 3.1.4 abstracts the reward into row, adjacency and victory):

- a rule factor (row, adjacency, or an imagined column/knight rule): ``-weight`` if x breaks it;
- ``completable`` (victory): ``+weight`` if the board can still be finished after x *under the
  rules h believes* (a player who does not know the row rule cannot foresee a row dead end);
- ``prefer_colour``: ``+weight`` for its colour (negative weight: a dislike).

pi_h(x) is proportional to exp(beta Q_h(x)) over the colours not excluded (a colour the player
returned after a warning is not picked again for that cell). The coach's emission for a staged
colour is log pi_h(x); the simulated player samples from pi of its own comprehension.
"""

from __future__ import annotations

import numpy as np

from coachbot.sim.sudoku.board import SudokuFactor
from coachbot.sim.sudoku.rules import N_COLOURS, PEERS, TRUE_RULES, Board
from coachbot.sim.sudoku.solver import Solver


class SudokuPolicies:
    """Q-values and log-policies of hypotheses (bit masks over ``factors``) at one decision.

    Example:
        >>> from coachbot.mind.factors import Factor
        >>> row = SudokuFactor(Factor("row", "the row rule", ""), "row_unique", 10.0)
        >>> pol = SudokuPolicies((row,), beta=1.0, solver=Solver())
        >>> board = (0,) + (-1,) * 35                      # red in the top-left corner
        >>> lp = pol.log_policies(board, 1, np.array([0, 1]))
        >>> bool(lp[1, 0] < lp[0, 0])                      # knowing the row rule, red next to it is unlikely
        True
    """

    def __init__(self, factors: tuple[SudokuFactor, ...], *, beta: float, solver: Solver):
        self.factors = factors
        self.beta = float(beta)
        self.solver = solver
        self.n = len(factors)
        self._rules = [(i, f.flag, f.weight) for i, f in enumerate(factors) if f.flag]
        self._prefs = [(i, f.colour, f.weight) for i, f in enumerate(factors) if f.kind == "prefer_colour"]
        victory = [i for i, f in enumerate(factors) if f.kind == "completable"]
        self._victory = victory[0] if victory else -1
        self._victory_weight = factors[victory[0]].weight if victory else 0.0

    def flags_of(self, h: int) -> int:
        """The rules hypothesis ``h`` believes in (a rule-flag int)."""
        out = 0
        for i, flag, _ in self._rules:
            if h >> i & 1:
                out |= flag
        return out

    def _breaks(self, board: Board, index: int, flag: int) -> np.ndarray:
        v = np.zeros(N_COLOURS)
        for p in PEERS[flag][index]:
            if board[p] >= 0:
                v[board[p]] = 1.0
        return v

    def completable_vector(self, board: Board, index: int, flags: int) -> np.ndarray:
        """1 where the board stays completable under ``flags`` after each colour, 0 where not, 0.5 undecided."""
        out = np.empty(N_COLOURS)
        for x in range(N_COLOURS):
            ok = self.solver.completable_after(board, index, x, flags)
            out[x] = 0.5 if ok is None else float(ok)
        return out

    def q_values(self, board: Board, index: int, hs: np.ndarray) -> np.ndarray:
        """``Q[len(hs), 6]``: each hypothesis's value for each colour in cell ``index``."""
        hs = np.asarray(hs, dtype=np.int64)
        q = np.zeros((len(hs), N_COLOURS))
        for i, flag, w in self._rules:
            known = (hs >> i) & 1
            if known.any():
                q -= w * known[:, None] * self._breaks(board, index, flag)[None, :]
        for i, colour, w in self._prefs:
            q[:, colour] += w * ((hs >> i) & 1)
        if self._victory >= 0:
            knows = ((hs >> self._victory) & 1).astype(bool)
            vectors: dict[int, np.ndarray] = {}
            for row in np.flatnonzero(knows):
                flags = self.flags_of(int(hs[row]))
                if flags not in vectors:
                    vectors[flags] = self.completable_vector(board, index, flags)
                q[row] += self._victory_weight * vectors[flags]
        return q

    def log_policies(self, board: Board, index: int, hs: np.ndarray, excluded: frozenset[int] = frozenset()) -> np.ndarray:
        """log pi_h(x | board, cell) as ``[len(hs), 6]``; excluded colours get -inf."""
        z = self.beta * self.q_values(board, index, hs)
        if excluded:
            if len(excluded) >= N_COLOURS:
                raise ValueError("every colour is excluded")
            z[:, sorted(excluded)] = -np.inf
        z = z - z.max(axis=1, keepdims=True)
        with np.errstate(divide="ignore"):
            return z - np.log(np.exp(z).sum(axis=1, keepdims=True))

    def doomed(self, board: Board, index: int) -> np.ndarray:
        """bool ``[6]``: True where placing the colour leaves the board impossible to finish (true rules).

        An undecided solver query counts as not doomed (the coach does not warn on a guess).
        """
        return np.array([self.solver.completable_after(board, index, x, TRUE_RULES) is False
                         for x in range(N_COLOURS)])
