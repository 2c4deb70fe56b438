"""The evacuation world: a building as an MDP, true and as someone believes it.

States are the passable cells. Exits and fires are terminal: entering an exit pays the exit
reward (+100 in the thesis), entering a fire the fire reward (-100), and every move costs the
step reward (-1). A believed world keeps the same cells and dynamics but only the exits and fires
its holder knows of; the evacuee plans in it, and the coach rolls that plan out in the true one.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from coachbot.planning import GridMDP, Rollout, Solution, expected_return, grid_mdp, most_likely_rollout, value_iteration
from coachbot.sim.evacuation.building import Building, Cell


@dataclass(frozen=True)
class Belief:
    """What someone believes about the building's rewards.

    Attributes:
        exits: Ids of the exits they know.
        fires: Cells they believe are on fire (possibly more than there are, after a vague warning).
    """

    exits: frozenset[str]
    fires: frozenset[Cell] = frozenset()

    def with_fires(self, cells) -> "Belief":
        return Belief(self.exits, self.fires | frozenset(cells))

    def without_fire(self, cell) -> "Belief":
        """The belief after standing in ``cell`` and seeing it does not burn."""
        return Belief(self.exits, self.fires - {cell})

    def with_exits(self, ids) -> "Belief":
        """The belief after hearing that these exits are there and clear."""
        return Belief(self.exits | frozenset(ids), self.fires)


class EvacuationWorld:
    """A building's true MDP plus solved believed MDPs, cached by belief."""

    def __init__(self, building: Building):
        self.building = building
        self.passable = np.array([[ch != "#" for ch in row] for row in building.terrain], dtype=bool)
        self.true_belief = Belief(frozenset(e.id for e in building.exits), frozenset(building.fires))
        self.grid = self._grid(self.true_belief)
        self._solve = lru_cache(maxsize=64)(self._solve_uncached)

    def _grid(self, belief: Belief) -> GridMDP:
        b = self.building
        enter = np.zeros(self.passable.shape)
        terminal = np.zeros(self.passable.shape, dtype=bool)
        for e in b.exits:
            if e.id in belief.exits:
                enter[e.cell] = b.rewards.exit
                terminal[e.cell] = True
        for cell in belief.fires:
            enter[cell] = b.rewards.fire
            terminal[cell] = True
        return grid_mdp(self.passable, enter_reward=enter, terminal=terminal, step_reward=b.rewards.step,
                        slip=b.dynamics.slip, gamma=b.dynamics.gamma)

    def _solve_uncached(self, belief: Belief) -> tuple[GridMDP, Solution]:
        grid = self.grid if belief == self.true_belief else self._grid(belief)
        return grid, value_iteration(grid.mdp)

    def solve(self, belief: Belief) -> tuple[GridMDP, Solution]:
        """Return the MDP of ``belief`` and its optimal solution (cached)."""
        return self._solve(belief)

    def policy(self, belief: Belief) -> np.ndarray:
        """Return the greedy policy of someone holding ``belief`` (actions per state)."""
        return self.solve(belief)[1].policy

    def rollout_in_truth(self, belief: Belief, start: Cell, max_steps: int | None = None) -> Rollout:
        """Roll out the plan of ``belief`` in the true building: where would that person really end up?

        This is Algorithm 2's forward rollout: actions from the believed policy, outcomes and
        rewards from the true world. It takes the most likely outcome each step.
        """
        steps = self.building.dynamics.max_steps if max_steps is None else max_steps
        return most_likely_rollout(self.grid.mdp, self.policy(belief), self.grid.state_of(start), max_steps=steps)

    def expected_return(self, belief: Belief, start: Cell, horizon: int) -> float:
        """The true expected return of the plan of ``belief`` from ``start`` within ``horizon`` steps (exact)."""
        return expected_return(self.grid.mdp, self.policy(belief), self.grid.state_of(start), horizon=horizon)

    def cell(self, state: int) -> Cell:
        return self.grid.cell_of(state)

    # --- what SPEAR needs (coachbot.explain.spear.SpearWorld) --------------------------------
    @property
    def mdp(self):
        """The true MDP."""
        return self.grid.mdp

    def with_bad_states(self, belief: Belief, states) -> Belief:
        """The belief after hearing "there's fire in these states"."""
        return belief.with_fires(self.grid.cell_of(int(s)) for s in states)

    def with_good_states(self, belief: Belief, states) -> Belief:
        """The belief after hearing "the exits at these states are clear" (states that are no exit are ignored)."""
        found = (self.exit_at(self.grid.cell_of(int(s))) for s in states)
        return belief.with_exits(e.id for e in found if e is not None)

    def undervalues(self, belief: Belief, state: int) -> bool:
        """True if ``state`` is an exit the belief lacks: one they never found."""
        exit_ = self.exit_at(self.grid.cell_of(int(state)))
        return exit_ is not None and exit_.id not in belief.exits

    def is_good(self, state: int) -> bool:
        return self.is_goal(state)

    def diverges(self, belief: Belief, state: int) -> bool:
        """True if the believed reward of entering ``state`` is wrong: a fire they don't know of."""
        cell = self.grid.cell_of(int(state))
        return self.is_fire(cell) and cell not in belief.fires

    def is_goal(self, state: int) -> bool:
        cell = self.grid.cell_of(int(state))
        return self.exit_at(cell) is not None and not self.is_fire(cell)

    def is_fire(self, cell: Cell) -> bool:
        return cell in self.true_belief.fires

    def exit_at(self, cell: Cell):
        return self.building.exit_at(cell)
