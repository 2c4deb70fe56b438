"""Rollouts of a policy through a :class:`TabularMDP`: most likely or sampled."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from coachbot.planning.mdp import TabularMDP


@dataclass(frozen=True)
class Rollout:
    """A trajectory s_0, a_0, r_0, s_1, ... ending at a terminal state or the step cap.

    Attributes:
        states: Visited states, ``len(actions) + 1`` of them.
        actions: Actions taken.
        rewards: R(s_t, a_t, s_{t+1}) per step.
        terminated: True if the last state is terminal.
    """

    states: tuple[int, ...]
    actions: tuple[int, ...]
    rewards: tuple[float, ...]
    terminated: bool

    @property
    def total(self) -> float:
        return float(sum(self.rewards))

    def cumulative(self) -> np.ndarray:
        """Return the running sum of rewards after each step."""
        return np.cumsum(self.rewards)


def _action(policy: np.ndarray, state: int, rng: np.random.Generator | None) -> int:
    if policy.ndim == 1:
        return int(policy[state])
    if rng is None:
        return int(np.argmax(policy[state]))
    return int(rng.choice(policy.shape[1], p=policy[state]))


def most_likely_rollout(mdp: TabularMDP, policy: np.ndarray, start: int, *, max_steps: int = 1_000) -> Rollout:
    """Follow the policy taking the most probable outcome each step (the thesis's "optimistic" rollout).

    ``policy`` is either actions ``[S]`` or action probabilities ``[S, A]`` (the most probable action
    is taken). Ties between outcomes go to the lowest outcome index.
    """
    return _rollout(mdp, policy, start, max_steps, rng=None)


def sampled_rollout(
    mdp: TabularMDP, policy: np.ndarray, start: int, rng: np.random.Generator, *, max_steps: int = 1_000
) -> Rollout:
    """Follow the policy sampling actions (for a stochastic policy) and outcomes from ``rng``."""
    return _rollout(mdp, policy, start, max_steps, rng=rng)


def _rollout(
    mdp: TabularMDP, policy: np.ndarray, start: int, max_steps: int, rng: np.random.Generator | None
) -> Rollout:
    states, actions, rewards = [int(start)], [], []
    s = int(start)
    for _ in range(max_steps):
        if mdp.terminal[s]:
            break
        a = _action(policy, s, rng)
        p = mdp.probs[a, s]
        k = int(np.argmax(p)) if rng is None else int(rng.choice(p.shape[0], p=p))
        nxt = int(mdp.next_states[a, s, k])
        actions.append(a)
        rewards.append(float(mdp.rewards[a, s, k]))
        states.append(nxt)
        s = nxt
    return Rollout(tuple(states), tuple(actions), tuple(rewards), bool(mdp.terminal[s]))


def step(mdp: TabularMDP, state: int, action: int, rng: np.random.Generator) -> tuple[int, float, int]:
    """Sample one transition; return (next state, reward, outcome index)."""
    p = mdp.probs[action, state]
    k = int(rng.choice(p.shape[0], p=p))
    return int(mdp.next_states[action, state, k]), float(mdp.rewards[action, state, k]), k


def expected_return(mdp: TabularMDP, policy: np.ndarray, start: int, *, horizon: int) -> float:
    """The exact expected undiscounted return of following ``policy`` from ``start`` for ``horizon`` steps.

    Backward induction over the true dynamics: V_0 = 0, V_t(s) = sum_k p_k (r_k + V_{t-1}(s'_k)), and
    terminal states are worth 0. In a deterministic MDP this is the most likely rollout's total.
    ``policy`` is actions ``[S]`` or probabilities ``[S, A]`` (the most probable action is taken).

    Example:
        >>> ns = np.array([[[1], [2], [2]]]); p = np.ones((1, 3, 1)); r = np.array([[[-1.0], [5.0], [0.0]]])
        >>> mdp = TabularMDP(ns, p, r, np.array([False, False, True]), 0.9, ("go",))
        >>> expected_return(mdp, np.zeros(3, int), 0, horizon=10), expected_return(mdp, np.zeros(3, int), 0, horizon=1)
        (4.0, -1.0)
    """
    acts = np.asarray(policy)
    acts = acts.argmax(axis=1) if acts.ndim == 2 else acts.astype(np.int64)
    idx = np.arange(mdp.n_states)
    probs, nexts = mdp.probs[acts, idx], mdp.next_states[acts, idx]  # [S, K]
    reward = (probs * mdp.rewards[acts, idx]).sum(axis=1)
    live = ~np.asarray(mdp.terminal, dtype=bool)
    value = np.zeros(mdp.n_states)
    for _ in range(max(0, int(horizon))):
        new = np.where(live, reward + (probs * value[nexts]).sum(axis=1), 0.0)
        if np.array_equal(new, value):
            break  # every route from here has ended: more steps add nothing
        value = new
    return float(value[int(start)])
