"""Hayes and Shah's policy queries over the evacuee's policy, answered with SPEAR-IP covers.

"When do you go north?" asks for the states where the policy takes an action; "what do you do
when you're in the kitchen?" for the actions taken in a set of states, each with the part of that
set where it is taken. Hayes and Shah minimised the state region's boolean description with
Quine-McCluskey; here it is the SPEAR-IP integer program (``relaxed_update``): the cheapest
predicate cover of the target states that keeps off the states where the policy does something
else. The computations are the shared :mod:`coachbot.explain.policy_queries`; this module maps a
building's cells to them. Pure computation: the session phrases the result.

Example:
    >>> from coachbot.sim.evacuation.building import load_building, default_building_path
    >>> from coachbot.sim.evacuation.world import EvacuationWorld
    >>> w = EvacuationWorld(load_building(default_building_path()))
    >>> by_action = actions_in(w, w.policy(w.true_belief), w.building.region_by_id("kitchen").cells)
    >>> list(by_action)[0], len(by_action['south'])
    ('south', 8)
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from coachbot.explain import policy_queries as pq
from coachbot.explain.describe import Update
from coachbot.explain.phrasing import Phrasebook
from coachbot.sim.evacuation.building import Cell
from coachbot.sim.evacuation.world import EvacuationWorld

#: Seconds SPEAR-IP may take for one answer before its best incumbent (or greedy cover) is used.
TIME_LIMIT = pq.TIME_LIMIT


def decision_states(world: EvacuationWorld, exclude: Iterable[int] = ()) -> list[int]:
    """States where the evacuee still chooses an action: passable, not an exit, not a fire, not in
    ``exclude`` (e.g. cells they believe are burning, where their believed policy means nothing)."""
    return pq.decision_states(world.grid.mdp, exclude)


def actions_in(world: EvacuationWorld, policy: np.ndarray, cells: Iterable[Cell],
               exclude: Iterable[int] = ()) -> dict[str, list[int]]:
    """The actions ``policy`` takes in ``cells`` (decision states only), each with its states, most used first."""
    return pq.actions_in(world.grid.mdp, policy, [world.grid.state_of(c) for c in cells],
                         decision_states(world, exclude))


def states_taking(world: EvacuationWorld, policy: np.ndarray, action: str,
                  exclude: Iterable[int] = ()) -> tuple[list[int], list[int]]:
    """(states where ``policy`` takes ``action``, decision states where it does not)."""
    return pq.states_taking(world.grid.mdp, policy, action, decision_states(world, exclude))


def states_routing(world: EvacuationWorld, policy: np.ndarray, through: Iterable[Cell],
                   exclude: Iterable[int] = ()) -> tuple[list[int], list[int]]:
    """(decision states whose most likely route in the true building enters ``through``, the others).

    ``through`` is an exit's cell ("when do you take the back door?") or a region's cells ("when
    do you go through the kitchen?"); a start inside ``through`` counts.
    """
    return pq.states_routing(world.grid.mdp, policy, [world.grid.state_of(c) for c in through],
                             decision_states(world, exclude), max_steps=world.building.dynamics.max_steps)


def describe_states(world: EvacuationWorld, predicates, targets: list[int], avoid: list[int],
                    templates: Phrasebook) -> Update | None:
    """SPEAR-IP's description of ``targets`` keeping off ``avoid``; None when there is nothing to describe.

    A cover that claims more wrong states than there are targets says more false than true, so
    the cells themselves are listed instead (thesis case 2's raw fallback).
    """
    return pq.describe_states(predicates, targets, avoid, coords=world.grid.cells + 1, templates=templates,  # spoken from 1
                              time_limit=TIME_LIMIT)
