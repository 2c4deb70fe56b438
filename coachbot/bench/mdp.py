"""``coachbot bench mdp``: vectorised value iteration against a naive per-state Python loop.

Both solve the same 4-connected gridworlds (5 actions, 15% slip, gamma 0.95, tolerance 1e-6) in
the same process. The naive loop is the textbook triple loop over states, actions and outcomes on
Python lists; it runs only up to :data:`NAIVE_MAX_STATES` states because it is slow.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from coachbot.bench.timing import median_seconds
from coachbot.planning import TabularMDP, open_grid, value_iteration

SIZES = (1_000, 10_000, 30_000, 100_000)
NAIVE_MAX_STATES = 10_000
TOL = 1e-6


def naive_value_iteration(mdp: TabularMDP, tol: float = TOL, max_iter: int = 100_000) -> tuple[list[float], int]:
    """Value iteration as a plain Python loop over every state, action and outcome (the baseline)."""
    ns, pr, rw = mdp.next_states.tolist(), mdp.probs.tolist(), mdp.rewards.tolist()
    terminal, gamma = mdp.terminal.tolist(), mdp.gamma
    n_s, n_a = mdp.n_states, mdp.n_actions
    values = [0.0] * n_s
    for iteration in range(1, max_iter + 1):
        new_values = [0.0] * n_s
        delta = 0.0
        for s in range(n_s):
            if terminal[s]:
                continue
            best = -float("inf")
            for a in range(n_a):
                total = 0.0
                for s2, p, r in zip(ns[a][s], pr[a][s], rw[a][s]):
                    total += p * (r + gamma * values[s2])
                if total > best:
                    best = total
            new_values[s] = best
            delta = max(delta, abs(best - values[s]))
        values = new_values
        if delta < tol:
            return values, iteration
    return values, max_iter


def run(*, quick: bool = False, sizes: tuple[int, ...] | None = None, repeats: int = 5,
        naive_repeats: int = 3) -> dict[str, Any]:
    """Run the benchmark and return ``{"benchmark": "mdp", "rows": [...]}``.

    ``quick`` runs 1k and 10k states once each, the naive loop at 1k only (a smoke test, not a
    measurement).

    Each row has ``method``, ``states``, ``seconds`` (median), ``iterations`` and, where the naive
    loop ran at that size, ``speedup`` (naive seconds / vectorised seconds, same process).
    """
    naive_max = NAIVE_MAX_STATES
    if quick:
        sizes, repeats, naive_repeats, naive_max = (1_000, 10_000), 1, 1, 1_100
    rows: list[dict[str, Any]] = []
    for size in sizes or SIZES:
        grid = open_grid(size, slip=0.15, gamma=0.95)
        mdp = grid.mdp
        fast_s, sol = median_seconds(lambda: value_iteration(mdp, tol=TOL), repeats)
        fast = {"method": "vectorised", "states": mdp.n_states, "seconds": fast_s, "iterations": sol.iterations}
        if mdp.n_states <= naive_max:
            slow_s, (values, iters) = median_seconds(lambda: naive_value_iteration(mdp), naive_repeats)
            if not np.allclose(values, sol.values, atol=1e-5):
                raise AssertionError("naive and vectorised value iteration disagree")
            rows.append({"method": "naive-loop", "states": mdp.n_states, "seconds": slow_s, "iterations": iters})
            fast["speedup"] = slow_s / fast_s
        rows.append(fast)
    return {"benchmark": "mdp", "settings": {"actions": 5, "slip": 0.15, "gamma": 0.95, "tol": TOL}, "rows": rows}
