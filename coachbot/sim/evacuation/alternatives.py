"""Roll out an alternative route against the coach's recommendation, for "why not ...?" and "what if ...?".

The recommendation is the best route from the evacuee's cell knowing the true building. An
alternative is a sequence of phases, each a policy followed until it reaches its goal cells:

* an exit X: head straight for X (the shortest route, knowing of no fire);
* a region R (or a single cell): head straight into R, then follow the recommendation;
* a direction: take one step that way, then follow the recommendation.

Both are rolled out in the true building (true outcomes, true rewards; a fire ends the episode).
With slip > 0 the outcomes are sampled ``k`` times from the generator passed in; otherwise the
single most likely rollout is used. Pure computation: no I/O.

Example:
    >>> from coachbot.sim.evacuation.building import load_building, default_building_path
    >>> from coachbot.sim.evacuation.world import EvacuationWorld
    >>> w = EvacuationWorld(load_building(default_building_path()))
    >>> start = w.building.start
    >>> alt = simulate(w, via_exit(w, w.building.exit_by_id("front")), start)
    >>> alt.p_fire, simulate(w, recommendation(w), start).p_fire
    (1.0, 0.0)
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from coachbot.explain import policy_queries
from coachbot.explain.policy_queries import Phase
from coachbot.planning import grid_mdp, value_iteration
from coachbot.sim.evacuation.building import Cell
from coachbot.sim.evacuation.world import EvacuationWorld

#: Sampled rollouts per route in a building with slip.
ROLLOUTS = 20


@dataclass(frozen=True)
class RouteStats:
    """What a route gives in the true building, over ``samples`` rollouts.

    Attributes:
        expected_return: Mean total reward.
        steps: Mean number of steps.
        p_fire: Fraction of rollouts that ended in a fire.
        p_exit: Fraction that got out.
        exit_id: The exit most often reached (None if none was).
        fire_cell: The fire most often run into (None if none was).
        samples: Number of rollouts (1 when the most likely one was used).
    """

    expected_return: float
    steps: float
    p_fire: float
    p_exit: float
    exit_id: str | None
    fire_cell: Cell | None
    samples: int


def recommendation(world: EvacuationWorld) -> list[Phase]:
    """The coach's route: the optimal policy of the true building."""
    return [Phase(world.policy(world.true_belief))]


def via_exit(world: EvacuationWorld, exit_) -> list[Phase]:
    """Head straight for one exit."""
    return [Phase(_policy_to(world, (exit_.cell,)))]


def via_cells(world: EvacuationWorld, cells) -> list[Phase]:
    """Head straight into ``cells`` (a region, or one cell), then follow the recommendation."""
    cells = tuple(sorted(c for c in cells if world.building.in_bounds(c) and not world.building.is_wall(c)))
    goal = frozenset(world.grid.state_of(c) for c in cells)
    return [Phase(_policy_to(world, cells), goal), *recommendation(world)]


def via_direction(world: EvacuationWorld, action_name: str) -> list[Phase]:
    """One step in a direction, then the recommendation."""
    action = world.grid.mdp.action_names.index(action_name)
    return [Phase(np.full(world.grid.mdp.n_states, action), max_steps=1), *recommendation(world)]


def simulate(world: EvacuationWorld, phases: list[Phase], start: Cell, rng: np.random.Generator | None = None,
             k: int = ROLLOUTS) -> RouteStats:
    """Roll ``phases`` out from ``start`` in the true building (:func:`~coachbot.explain.policy_queries.simulate`:
    fires and exits are terminal); sample ``k`` times if slip > 0 and ``rng`` is given."""
    grid = world.grid
    fire = np.array([world.is_fire(grid.cell_of(s)) for s in range(grid.mdp.n_states)])
    out = np.array([world.exit_at(grid.cell_of(s)) is not None for s in range(grid.mdp.n_states)])
    r = policy_queries.simulate(grid.mdp, phases, grid.state_of(start), bad=fire, goal=out,
                                max_steps=world.building.dynamics.max_steps,
                                rng=rng if world.building.dynamics.slip > 0 else None, k=k)
    return RouteStats(
        expected_return=r.expected_return, steps=r.steps, p_fire=r.p_bad, p_exit=r.p_goal,
        exit_id=None if r.goal_end is None else world.exit_at(grid.cell_of(r.goal_end)).id,
        fire_cell=None if r.first_bad is None else grid.cell_of(r.first_bad), samples=r.samples)


def _policy_to(world: EvacuationWorld, cells: tuple[Cell, ...]) -> np.ndarray:
    return _solve_to(world, tuple(cells))


@lru_cache(maxsize=32)
def _solve_to(world: EvacuationWorld, cells: tuple[Cell, ...]) -> np.ndarray:
    # The straight route: ``cells`` are the only goal and no fire is known, so the shortest way there.
    b = world.building
    enter = np.zeros(world.passable.shape)
    terminal = np.zeros(world.passable.shape, dtype=bool)
    for c in cells:
        enter[c] = b.rewards.exit
        terminal[c] = True
    grid = grid_mdp(world.passable, enter_reward=enter, terminal=terminal, step_reward=b.rewards.step, slip=b.dynamics.slip,
                    gamma=b.dynamics.gamma)
    return value_iteration(grid.mdp).policy
