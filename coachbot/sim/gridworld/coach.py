"""RARE on a gridworld: the coach's belief from observed moves, and Algorithm 1's correction.

The emission of hypothesis h for a move s -> s' is log sum_a pi_h(a | s) T(s' | s, a): only the
move's effect is observed (thesis 3.1.3: observations "correspond to the effects of the action").
The value of a comprehension is Algorithm 1's forward rollout: follow the most likely action of
pi_h (and the most likely outcome) from the current cell until a terminal cell or the step cap,
adding up the *true* reward. Letting the agent go on is worth V(h); telling it factor i, V(h + i).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from coachbot.mind.comprehension import ComprehensionFilter
from coachbot.mind.factors import summarise
from coachbot.mind.intervention import Intervention, decide
from coachbot.planning.rollout import Rollout, most_likely_rollout
from coachbot.sim.gridworld.domain import Cell, TwoRewardsDomain


@dataclass(frozen=True)
class GridDecision:
    """A decision with the rollout Algorithm 1's feedback describes (the estimated player's route)."""

    intervention: Intervention
    route: Rollout


class GridMind:
    """The coach's model of the agent on a two-rewards grid."""

    def __init__(self, domain: TwoRewardsDomain, *, backend: str = "pomegranate"):
        self.domain = domain
        self.space = domain.space
        self.grid = domain.true_grid
        self.hyps = domain.hypotheses()
        self.filter = ComprehensionFilter(self.space.n, sticky=domain.belief.sticky, backend=backend)
        self.real = [i for i, f in enumerate(domain.factors) if not f.factor.imagined]
        self._all = np.arange(self.space.size)

    def observe_move(self, before: Cell, after: Cell) -> None:
        if self.space.n == 0:
            return
        e = self.hyps.move_log_likelihood(self._all, self.grid.state_of(before), self.grid.state_of(after))
        self.filter.observe(e)

    def explained(self, factor: int) -> None:
        self.filter.explain(factor, self.domain.belief.learn)

    def posterior(self) -> np.ndarray:
        return self.filter.posterior(self.domain.belief.observation)

    def rollout(self, h: int, cell: Cell, steps_left: int) -> Rollout:
        policy = self.hyps.log_policies(np.array([h]))[0].argmax(axis=1)
        return most_likely_rollout(self.grid.mdp, policy, self.grid.state_of(cell), max_steps=max(steps_left, 0))

    def values(self, hs: np.ndarray, cell: Cell, steps_left: int) -> np.ndarray:
        return np.array([self.rollout(int(h), cell, steps_left).total for h in hs])

    def decide(self, cell: Cell, steps_left: int) -> GridDecision:
        """Interrupt now? Algorithm 1 on the most likely comprehension, benefit against the interrupt cost."""
        cache: dict[int, float] = {}

        def values(hs: np.ndarray) -> np.ndarray:
            out = []
            for h in hs.tolist():
                if h not in cache:
                    cache[h] = self.rollout(h, cell, steps_left).total
                out.append(cache[h])
            return np.array(out)

        post = self.posterior()
        inter = decide(post, self.real, values, values, self.domain.costs.interrupt)
        return GridDecision(inter, self.rollout(inter.correction.estimate, cell, steps_left))

    def end_place(self, route: Rollout) -> tuple[str | None, Cell]:
        """Where a route ends: the factor's place phrase if it ends on a factor cell."""
        cell = self.grid.cell_of(route.states[-1])
        for f in self.domain.factors:
            if f.cell == cell:
                return f.place, cell
        return None, cell

    def summary(self, top: int = 8) -> dict:
        """The belief for the ``comprehension`` event (see :func:`coachbot.mind.factors.summarise`)."""
        return summarise(self.space, self.posterior(), moves=self.filter.moves,
                         observation=self.domain.belief.observation, log_likelihood=self.filter.log_likelihood, top=top)
