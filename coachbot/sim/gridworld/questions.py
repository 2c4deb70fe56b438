"""Contrastive and policy questions on a two-rewards grid: the routes and state sets, on :mod:`coachbot.explain.policy_queries`.

"Why not go to the +10?" and "what if I go right?" are answered by rolling the alternative out
against the coach's recommendation in the *true* MDP (real factors only). The recommendation is
the optimal policy of the true grid. An alternative is a list of phases
(:class:`~coachbot.explain.policy_queries.Phase`):

* a reward factor (or any cell): head straight for its cell (the shortest way there, knowing of
  nothing else), then follow the recommendation;
* a direction: one step that way, then the recommendation.

With slip > 0 and a generator, ``k`` rollouts are sampled; otherwise the most likely one is used.

"When do you go up?" and "what do you do in row 1?" are Hayes and Shah's queries about the
optimal policy (``policy_queries.states_taking`` / ``actions_in``); "when do you go to the
+100?" asks for the states whose route ends on a factor (:func:`states_reaching`). The session
describes them with SPEAR-IP (``policy_queries.describe_states``) over :func:`grid_predicates`.
Pure computation, no I/O.

Example:
    >>> from coachbot.paths import domains_dir
    >>> from coachbot.sim.gridworld.domain import load_two_rewards
    >>> d = load_two_rewards(domains_dir() / "two-rewards" / "fig32.toml")
    >>> to_ten = simulate(d, via_factor(d, 0), d.start, d.max_steps)
    >>> mine = simulate(d, recommendation(d), d.start, d.max_steps)
    >>> (to_ten.total, to_ten.steps, to_ten.end), (mine.total, mine.steps, mine.end)
    ((4.0, 6.0, (0, 0)), (94.0, 6.0, (0, 6)))
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from coachbot.explain import policy_queries as pq
from coachbot.explain.phrasing import Phrasebook
from coachbot.explain.policy_queries import Phase
from coachbot.explain.predicates import (
    Predicate,
    PredicateSet,
    from_columns,
    with_composites,
)
from coachbot.planning import grid_mdp, value_iteration
from coachbot.planning.grid import ACTION_NAMES
from coachbot.sim.gridworld.domain import Cell, TwoRewardsDomain


@dataclass(frozen=True)
class RouteStats:
    """What a route gives in the true grid, over ``samples`` rollouts.

    Attributes:
        total: Mean total (undiscounted) true reward, as RARE's values are counted.
        steps: Mean number of steps.
        end: The cell most often ended on.
        factor: Index of the real factor on ``end`` (None: none).
        p_reward: Fraction of rollouts ending on a reward cell (a terminal one).
        samples: Rollouts (1: the most likely one).
    """

    total: float
    steps: float
    end: Cell
    factor: int | None
    p_reward: float
    samples: int


@lru_cache(maxsize=8)
def optimal_policy(domain: TwoRewardsDomain) -> np.ndarray:
    """The coach's recommendation: the optimal policy of the true grid (an action per state)."""
    return value_iteration(domain.true_grid.mdp).policy


@lru_cache(maxsize=32)
def _policy_to(domain: TwoRewardsDomain, cell: Cell) -> np.ndarray:
    # The straight way to one cell: it is the only reward, and the world's terminal cells stay terminal.
    enter = np.zeros(domain.passable.shape)
    enter[cell] = 100.0
    terminal = domain.terminal.copy()
    terminal[cell] = True
    g = grid_mdp(domain.passable, enter_reward=enter, terminal=terminal, step_reward=-1.0, slip=domain.slip,
                 gamma=domain.gamma)
    return value_iteration(g.mdp).policy


def recommendation(domain: TwoRewardsDomain) -> list[Phase]:
    return [Phase(optimal_policy(domain))]


def via_factor(domain: TwoRewardsDomain, factor: int) -> list[Phase]:
    """Head straight for a factor's cell (then, if it is not terminal, the recommendation)."""
    return via_cell(domain, domain.factors[factor].cell)


def via_cell(domain: TwoRewardsDomain, cell: Cell) -> list[Phase]:
    """Head straight for ``cell``, then follow the recommendation."""
    goal = frozenset({domain.true_grid.state_of(cell)})
    return [Phase(_policy_to(domain, cell), goal), *recommendation(domain)]


def via_direction(domain: TwoRewardsDomain, action: str) -> list[Phase]:
    """One step ``action`` (a name of :data:`ACTION_NAMES`), then the recommendation."""
    n = domain.true_grid.mdp.n_states
    return [Phase(np.full(n, ACTION_NAMES.index(action)), max_steps=1), *recommendation(domain)]


def simulate(domain: TwoRewardsDomain, phases: list[Phase], start: Cell, steps_left: int,
             rng: np.random.Generator | None = None, k: int = pq.ROLLOUTS) -> RouteStats:
    """Roll ``phases`` out from ``start`` for at most ``steps_left`` steps in the true grid."""
    grid = domain.true_grid
    mdp = grid.mdp
    r = pq.simulate(mdp, phases, grid.state_of(start), bad=np.zeros(mdp.n_states, dtype=bool),
                    max_steps=max(int(steps_left), 0), rng=rng if domain.slip > 0 else None, k=k)
    end = grid.cell_of(r.end)
    factor = next((i for i, f in enumerate(domain.factors) if f.cell == end and not f.factor.imagined), None)
    return RouteStats(r.expected_return, r.steps, end, factor, r.p_goal, r.samples)


# ---------------------------------------------------------------------- the policy's state regions
def decision_states(domain: TwoRewardsDomain) -> list[int]:
    """States where the agent still chooses an action (not on a terminal cell)."""
    return pq.decision_states(domain.true_grid.mdp)


def states_taking(domain: TwoRewardsDomain, policy: np.ndarray, action: str) -> tuple[list[int], list[int]]:
    """(decision states where ``policy`` takes ``action``, decision states where it does not)."""
    return pq.states_taking(domain.true_grid.mdp, policy, action, decision_states(domain))


def states_reaching(domain: TwoRewardsDomain, policy: np.ndarray, factor: int) -> tuple[list[int], list[int]]:
    """(decision states whose most likely route under ``policy`` ends on ``factor``'s cell, the others)."""
    yes, no = [], []
    for s in decision_states(domain):
        r = simulate(domain, [Phase(policy)], domain.true_grid.cell_of(s), domain.max_steps)
        (yes if r.factor == factor else no).append(s)
    return yes, no


def actions_in(domain: TwoRewardsDomain, policy: np.ndarray, cells) -> dict[str, list[int]]:
    """The actions ``policy`` takes in ``cells`` (decision states only), each with its states, most used first."""
    grid = domain.true_grid
    return pq.actions_in(grid.mdp, policy, [grid.state_of(c) for c in cells], decision_states(domain))


def grid_predicates(domain: TwoRewardsDomain, say: Callable[..., str], *, composite: int = 2,
                    templates: Phrasebook) -> PredicateSet:
    """Rows, columns, the four halves and the cells next to each real factor, and their intersections.

    ``say(key, **fields)`` phrases them (keys ``grid_pred_row``, ``grid_pred_col``, ``grid_pred_half``
    with ``side`` in top/bottom/left/right, ``grid_pred_near`` with ``place``); ``templates`` (SPEAR's)
    phrases the composites.
    """
    grid = domain.true_grid
    cells = np.asarray(grid.cells)
    h, w = domain.passable.shape
    preds: list[Predicate] = []
    cols: list[np.ndarray] = []

    def add(pred: Predicate, mask: np.ndarray) -> None:
        states = np.flatnonzero(mask)
        if len(states):
            preds.append(pred)
            cols.append(states)

    for r in range(h):
        add(Predicate(f"row:{r}", say("grid_pred_row", row=r + 1), kind="area"), cells[:, 0] == r)
    for c in range(w):
        add(Predicate(f"col:{c}", say("grid_pred_col", col=c + 1), kind="area"), cells[:, 1] == c)
    halves = {"top": 2 * cells[:, 0] < h, "bottom": 2 * cells[:, 0] >= h,
              "left": 2 * cells[:, 1] < w - 1, "right": 2 * cells[:, 1] > w - 1}
    for side, mask in halves.items():
        add(Predicate(f"half:{side}", say("grid_pred_half", side=say(f"grid_side_{side}")), kind="half"), mask)
    for f in domain.factors:
        if not f.factor.imagined:
            near = np.abs(cells - np.asarray(f.cell)).max(axis=1) == 1
            add(Predicate(f"near:{f.factor.id}", say("grid_pred_near", place=f.place), kind="area"), near)
    return with_composites(from_columns(preds, cols, len(cells)), composite, templates=templates)
