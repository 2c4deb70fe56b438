"""Worlds whose agent can be wrong about where the good and bad rewards are (SPEAR's novices).

The three study scenarios of thesis 3.2.6 (navigation, fire rescue, tabletop cleaning) share one
shape: every state has a reward for *entering* it and may end the episode, the truth differs from
what the agent believes, and the coach corrects the agent with "there's a bad (good) reward in
<these states>". :class:`BeliefWorld` holds that shape and implements SPEAR's world protocol
(:class:`~coachbot.explain.spear.SpearWorld`, and :class:`~coachbot.explain.spear.PositiveSpearWorld`
for positive updates); a subclass only says how per-state rewards become an MDP (a gridworld, a
chain of objects).

A :class:`RewardBelief` is the agent's prior (or the truth) plus what it was told and what it saw:
states it was told are bad take the ``told_bad`` reward, states told good the ``told_good`` one,
and states it has stood in and found different from what it expected take their true reward.

Example:
    >>> import numpy as np
    >>> from coachbot.planning.grid import grid_mdp
    >>> class Line(BeliefWorld):   # four cells in a row, the last a +10 goal, the third secretly -5
    ...     def _mdp(self, enter, terminal):
    ...         return grid_mdp(np.ones((1, 4), bool), enter_reward=enter[None], terminal=terminal[None]).mdp
    >>> w = Line(np.array([0, 0, -5, 10.]), np.array([0, 0, 0, 1], bool), np.array([0, 0, 0, 10.]),
    ...          np.array([0, 0, 0, 1], bool), told_bad=Told(-5.0), told_good=Told(10.0, True))
    >>> b = RewardBelief()
    >>> w.diverges(b, 2), w.diverges(w.with_bad_states(b, [2]), 2), w.is_goal(3)
    (True, False, True)
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from coachbot.planning import (
    Rollout,
    Solution,
    TabularMDP,
    expected_return,
    most_likely_rollout,
    value_iteration,
)

#: Solved beliefs kept per world (each a value iteration); a session meets a handful.
CACHE_SIZE = 128


@dataclass(frozen=True)
class Told:
    """What an agent assumes about a state it is told is bad (or good): its reward, and if it ends the episode."""

    reward: float
    terminal: bool = False


@dataclass(frozen=True)
class RewardBelief:
    """What someone believes about a world's rewards.

    Attributes:
        base: ``"agent"`` (the agent's prior, from the domain file) or ``"true"`` (the true rewards:
            the belief whose policy is pi*).
        bad: States they were told are bad.
        good: States they were told are good.
        seen: States they have been in and so know the true reward of (this wins over what they were told).
    """

    base: str = "agent"
    bad: frozenset[int] = frozenset()
    good: frozenset[int] = frozenset()
    seen: frozenset[int] = frozenset()

    def __post_init__(self) -> None:
        if self.base not in ("agent", "true"):
            raise ValueError(f"base must be 'agent' or 'true', got {self.base!r}")

    def told_bad(self, states) -> "RewardBelief":
        return RewardBelief(self.base, self.bad | frozenset(int(s) for s in states), self.good, self.seen)

    def told_good(self, states) -> "RewardBelief":
        return RewardBelief(self.base, self.bad, self.good | frozenset(int(s) for s in states), self.seen)

    def saw(self, states) -> "RewardBelief":
        return RewardBelief(self.base, self.bad, self.good, self.seen | frozenset(int(s) for s in states))

    def to_data(self) -> dict:
        """A JSON-ready summary (sorted state lists) for ``belief`` events."""
        return {"base": self.base, "bad": sorted(self.bad), "good": sorted(self.good), "seen": sorted(self.seen)}


class BeliefWorld(ABC):
    """A world of per-state entry rewards, true and believed. Subclasses implement :meth:`_mdp`.

    Args:
        true_enter: float ``[S]``, the true reward for entering each state.
        true_terminal: bool ``[S]``, the states that truly end the episode.
        prior_enter: float ``[S]``, what the agent believes before any update.
        prior_terminal: bool ``[S]``, which states the agent believes end the episode.
        told_bad: What the agent assumes of a state it is told is bad.
        told_good: What it assumes of a state it is told is good.

    A state is *bad* when its entry reward is below 0 and *good* when above 0 (its valence).
    """

    true_belief = RewardBelief("true")

    def __init__(self, true_enter, true_terminal, prior_enter, prior_terminal, *, told_bad: Told, told_good: Told):
        self.true_enter = np.asarray(true_enter, dtype=float)
        self.true_terminal = np.asarray(true_terminal, dtype=bool)
        self.prior_enter = np.asarray(prior_enter, dtype=float)
        self.prior_terminal = np.asarray(prior_terminal, dtype=bool)
        n = len(self.true_enter)
        for name in ("true_terminal", "prior_enter", "prior_terminal"):
            if getattr(self, name).shape != (n,):
                raise ValueError(f"{name} has shape {getattr(self, name).shape}, expected ({n},)")
        if told_bad.reward >= 0 or told_good.reward <= 0:
            raise ValueError(f"told_bad must be < 0 and told_good > 0, got {told_bad.reward!r}, {told_good.reward!r}")
        self.told_bad, self.told_good = told_bad, told_good
        self.true_valence = np.sign(self.true_enter).astype(np.int8)
        self._solve = lru_cache(maxsize=CACHE_SIZE)(self._solve_uncached)
        self._rewards = lru_cache(maxsize=CACHE_SIZE)(self._rewards_uncached)

    # ----------------------------------------------------------------- subclass hook
    @abstractmethod
    def _mdp(self, enter: np.ndarray, terminal: np.ndarray) -> TabularMDP:
        """The MDP whose entry rewards and terminal states are ``enter`` and ``terminal`` (per state)."""

    # ----------------------------------------------------------------- beliefs
    def _rewards_uncached(self, belief: RewardBelief) -> tuple[np.ndarray, np.ndarray]:
        if belief.base == "true":
            enter, terminal = self.true_enter.copy(), self.true_terminal.copy()
        else:
            enter, terminal = self.prior_enter.copy(), self.prior_terminal.copy()
        for states, told in ((belief.good, self.told_good), (belief.bad, self.told_bad)):  # bad wins over good
            idx = np.fromiter(states, dtype=np.int64, count=len(states))
            enter[idx], terminal[idx] = told.reward, told.terminal
        seen = np.fromiter(belief.seen, dtype=np.int64, count=len(belief.seen))
        enter[seen], terminal[seen] = self.true_enter[seen], self.true_terminal[seen]
        enter.flags.writeable = terminal.flags.writeable = False
        return enter, terminal

    def believed(self, belief: RewardBelief) -> tuple[np.ndarray, np.ndarray]:
        """The believed entry reward and terminal flag of every state (read-only arrays, cached)."""
        return self._rewards(belief)

    def _solve_uncached(self, belief: RewardBelief) -> tuple[TabularMDP, Solution]:
        mdp = self._mdp(*self.believed(belief))
        return mdp, value_iteration(mdp)

    def solve(self, belief: RewardBelief) -> tuple[TabularMDP, Solution]:
        """The MDP of ``belief`` and its optimal solution (cached per belief)."""
        return self._solve(belief)

    # ----------------------------------------------------------------- SpearWorld
    @property
    def mdp(self) -> TabularMDP:
        """The true MDP."""
        return self.solve(self.true_belief)[0]

    def policy(self, belief: RewardBelief) -> np.ndarray:
        """The greedy policy of someone holding ``belief``."""
        return self.solve(belief)[1].policy

    def with_bad_states(self, belief: RewardBelief, states) -> RewardBelief:
        return belief.told_bad(states)

    def with_good_states(self, belief: RewardBelief, states) -> RewardBelief:
        return belief.told_good(states)

    def valence(self, belief: RewardBelief) -> np.ndarray:
        """-1, 0 or +1 per state: whether ``belief`` holds it bad, neutral or good."""
        return np.sign(self.believed(belief)[0]).astype(np.int8)

    def diverges(self, belief: RewardBelief, state: int) -> bool:
        """True if ``state`` is bad and ``belief`` doesn't hold it bad (a negative update would help)."""
        s = int(state)
        return bool(self.true_valence[s] < 0 <= self.believed(belief)[0][s])

    def undervalues(self, belief: RewardBelief, state: int) -> bool:
        """True if ``state`` is good and ``belief`` doesn't hold it good (a positive update would help)."""
        s = int(state)
        return bool(self.true_valence[s] > 0 >= self.believed(belief)[0][s])

    def is_good(self, state: int) -> bool:
        return bool(self.true_valence[int(state)] > 0)

    def is_bad(self, state: int) -> bool:
        return bool(self.true_valence[int(state)] < 0)

    def is_goal(self, state: int) -> bool:
        """A state that truly ends the episode with a reward (a goal, a rescue, the end of the table)."""
        s = int(state)
        return bool(self.true_terminal[s] and self.true_enter[s] >= 0)

    # ----------------------------------------------------------------- the agent in the world
    def observe(self, belief: RewardBelief, state: int) -> RewardBelief:
        """The belief after standing in ``state``: its true reward is learnt if it was believed otherwise."""
        s = int(state)
        enter, terminal = self.believed(belief)
        if enter[s] == self.true_enter[s] and terminal[s] == self.true_terminal[s]:
            return belief
        return belief.saw([s])

    def rollout_in_truth(self, belief: RewardBelief, start: int, max_steps: int = 1_000) -> Rollout:
        """Algorithm 2's forward rollout: the believed policy's actions, the true world's outcomes (most likely)."""
        return most_likely_rollout(self.mdp, self.policy(belief), int(start), max_steps=max_steps)

    def expected_return(self, belief: RewardBelief, start: int, horizon: int) -> float:
        """The true expected return of the policy of ``belief`` from ``start`` within ``horizon`` steps (exact)."""
        return expected_return(self.mdp, self.policy(belief), int(start), horizon=horizon)

    def states_where(self, valence: int) -> np.ndarray:
        """The states whose true valence is ``valence`` (-1 bad, 0 neutral, +1 good)."""
        return np.flatnonzero(self.true_valence == valence)
