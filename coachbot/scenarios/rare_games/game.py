"""What RARE's two games (Sudoku and two-rewards) share: the compliance model, the simulated
player's comprehension, the heavy model a front end may warm up, and the log's record of the model.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from coachbot.dialogue.templates import Templates
from coachbot.scenarios.conversation import Conversation
from coachbot.scenarios.rare_games.words import compliance_appendix
from coachbot.sim.rare_params import Compliance, load_compliance, simulated_comprehension

class RareGame(Conversation):
    """A RARE game's session: a :class:`Conversation` with the compliance model and the RARE-HMM backend."""

    capability = "rare"

    def __init__(self, domain: Any, *, seed: int, condition: str, templates: Templates, backend: str) -> None:
        super().__init__(domain, seed=seed, condition=condition, templates=templates)
        self.compliance: Compliance = domain.compliance or load_compliance()
        # Modules a front end may import in the background before the first move needs them.
        self.warm_modules = ("pomegranate.hmm",) if backend == "pomegranate" else ()
        self.interruptions = 0
        self.last_decision: dict[str, Any] | None = None  # the last speak-or-not decision, for "why (not)?"

    def simulated_comprehension(self, rng: np.random.Generator) -> int:
        """The simulated player's comprehension: which factors it knows, drawn from the domain's player model."""
        d = self.domain
        return simulated_comprehension(d.space, d.factors, d.player, rng)

    def source_appendix(self) -> str:
        return compliance_appendix(self.domain, self.compliance)
