"""RARE for the colour Sudoku: the coach's belief about the player and its decision at staging.

Every staged block is an observation: the emission of hypothesis h is log pi_h(colour | board,
cell), with the colours the player already returned for that cell excluded (they will not be
picked again). The belief is the comprehension HMM's filter (:mod:`coachbot.mind.comprehension`).

At staging the coach decides (:func:`coachbot.mind.intervention.decide`): letting the player go on
means the staged block is placed, worth ``-failure`` if it dooms the board and 0 otherwise; after
a correction the player puts it back and picks again from the corrected policy, worth ``-failure``
times the chance that the new pick dooms the board. The justification says which constraint would
break (:mod:`coachbot.sim.sudoku.explain`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from coachbot.mind.comprehension import ComprehensionFilter
from coachbot.mind.factors import summarise
from coachbot.mind.intervention import Intervention, decide
from coachbot.sim.sudoku.board import SudokuDomain
from coachbot.sim.sudoku.explain import Breakage, explain_failure
from coachbot.sim.sudoku.policies import SudokuPolicies
from coachbot.sim.sudoku.rules import N_COLOURS, Board
from coachbot.sim.sudoku.solver import Solver


@dataclass(frozen=True)
class StagingDecision:
    """The coach's decision about a staged block, with the constraint that would break."""

    intervention: Intervention
    doomed: bool
    breakage: Breakage | None


class SudokuMind:
    """The coach's model of the player in one Sudoku game.

    Args:
        domain: The board file (factors, beta, belief and cost parameters).
        solver: The game's solver (shared cache).
        backend: ``"pomegranate"`` or ``"numpy"`` for the comprehension filter.
    """

    def __init__(self, domain: SudokuDomain, solver: Solver, *, backend: str = "pomegranate"):
        self.domain = domain
        self.space = domain.space
        self.policies = SudokuPolicies(domain.factors, beta=domain.player.beta, solver=solver)
        self.filter = ComprehensionFilter(self.space.n, sticky=domain.belief.sticky, backend=backend)
        self.real = [i for i, f in enumerate(domain.factors) if not f.factor.imagined]
        self._all = np.arange(self.space.size)

    def observe_stage(self, board: Board, index: int, colour: int, excluded: frozenset[int]) -> None:
        """Condition the belief on the player staging ``colour`` for cell ``index``."""
        if self.space.n == 0:
            return  # nothing to learn about: the posterior stays uniform
        # A colour put back after a warning is assumed not to be picked again; a player who picks it
        # anyway shows that it was not excluded for them (and conditioning on a move every
        # hypothesis gives probability 0 would say nothing at all).
        lp = self.policies.log_policies(board, index, self._all, excluded - {colour})[:, colour]
        self.filter.observe(lp)

    def explained(self, factor: int) -> None:
        """The coach told the player ``factor``; they may have learned it."""
        self.filter.explain(factor, self.domain.belief.learn)

    def posterior(self) -> np.ndarray:
        return self.filter.posterior(self.domain.belief.observation)

    def decide(self, board: Board, index: int, staged: int, excluded: frozenset[int]) -> StagingDecision:
        """Whether to interrupt the player who has ``staged`` a colour for cell ``index``."""
        failure = self.domain.costs.failure
        doomed = self.policies.doomed(board, index)
        again = frozenset(excluded | {staged})

        def go_on(hs: np.ndarray) -> np.ndarray:
            return np.full(len(hs), -failure if doomed[staged] else 0.0)

        def values(hs: np.ndarray) -> np.ndarray:
            if len(again) >= N_COLOURS:
                return go_on(hs)  # no other colour left to pick: a correction cannot help
            p = np.exp(self.policies.log_policies(board, index, hs, again))
            return -failure * (p @ doomed.astype(float))

        intervention = decide(self.posterior(), self.real, values, go_on, self.domain.costs.interrupt)
        breakage = explain_failure(board, index, staged) if doomed[staged] else None
        return StagingDecision(intervention, bool(doomed[staged]), breakage)

    def summary(self, top: int = 8) -> dict:
        """The belief for the ``comprehension`` event (see :func:`coachbot.mind.factors.summarise`)."""
        return summarise(self.space, self.posterior(), moves=self.filter.moves,
                         observation=self.domain.belief.observation, log_likelihood=self.filter.log_likelihood, top=top)
