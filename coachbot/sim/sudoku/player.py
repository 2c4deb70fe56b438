"""The simulated Sudoku player: Boltzmann-rational under its own (incomplete) comprehension.

The player knows a subset of the reward factors (by default every real factor but one) and picks
the colour for its next cell from pi of that comprehension. When the coach warns it about a
staged block, it heeds the warning (returns the block and never stages that colour in that cell
again) with the compliance model's probability for the condition, and, if the warning named the
factor it lacks, learns that factor with the model's learning probability.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from coachbot.sim.rare_params import Compliance
from coachbot.sim.sudoku.policies import SudokuPolicies
from coachbot.sim.sudoku.rules import Board


@dataclass
class SimulatedPlayer:
    """A simulated player.

    Attributes:
        comprehension: The hypothesis bit mask the player acts on.
        compliance: How it reacts to warnings.
        rng: Its own random generator.
        learned: Factors it learned from the coach.
    """

    comprehension: int
    compliance: Compliance
    rng: np.random.Generator
    learned: list[int] = field(default_factory=list)

    def choose(self, policies: SudokuPolicies, board: Board, index: int, excluded: frozenset[int]) -> int:
        """A colour for cell ``index``, never one of ``excluded`` (returned after a warning)."""
        lp = policies.log_policies(board, index, np.array([self.comprehension]), excluded)[0]
        p = np.exp(lp)
        return int(self.rng.choice(len(p), p=p / p.sum()))

    def react(self, condition: str, factor: int | None) -> tuple[bool, bool]:
        """React to a warning: return (heeds, learned). The draws happen in a fixed order, so runs replay."""
        heed_draw, learn_draw = self.rng.random(), self.rng.random()
        heeds = heed_draw < self.compliance.heed(condition)
        learned = False
        if factor is not None and not self.comprehension >> factor & 1 and learn_draw < self.compliance.learn(condition):
            self.comprehension |= 1 << factor
            self.learned.append(factor)
            learned = True
        return heeds, learned
