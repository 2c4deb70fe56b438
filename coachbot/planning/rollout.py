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
