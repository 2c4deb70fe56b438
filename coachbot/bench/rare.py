"""``coachbot bench rare``: the per-move belief update over 2^n hypotheses, exact against pruned.

For n = 3..10 reward factors, on gridworlds and on the colour Sudoku, simulated players (each
lacking one random factor, Boltzmann-rational) make moves; every method updates its belief after
each move, side by side on the same moves:

- ``exact``: every hypothesis's policy is built up front (``precompute_seconds``: 2^n batched
  value iterations on a grid; nothing on a board, where a policy is a one-step look-ahead), then
  each move updates all 2^n (numpy forward step);
- ``exact-pomegranate``: the thesis's RARE-HMM family scored by pomegranate's ``DenseHMM``
  forward over the whole trajectory so far, after every move (policies as ``exact``);
- ``pruned-top8``: the beam of :mod:`coachbot.mind.pruned` (started around both ends of the
  lattice), which builds policies only for the hypotheses it looks at, lazily (no precompute).

``seconds`` is the median per-move update; ``amortised_seconds`` adds the precompute spread over
the moves; ``agreement`` is the share of moves where the method's top hypothesis is one of the
exact posterior's best (ties included); ``emissions`` counts hypothesis-move likelihoods
evaluated and ``policies`` (gridworlds) the hypothesis policies built by value iteration.
The pomegranate method's time is its emissions for the new move plus the forward pass.
"""

from __future__ import annotations

import time

import numpy as np

from coachbot.mind.comprehension import ComprehensionFilter
from coachbot.mind.factors import Factor
from coachbot.mind.grid_policies import GridHypotheses
from coachbot.mind.hmm import family_log_likelihoods
from coachbot.mind.pruned import BeamBelief
from coachbot.planning.grid import grid_mdp
from coachbot.planning.rollout import step as mdp_step
from coachbot.sim.sudoku.board import SudokuFactor, load_sudoku
from coachbot.paths import domains_dir
from coachbot.sim.sudoku.game import SudokuGame
from coachbot.sim.sudoku.policies import SudokuPolicies
from coachbot.sim.sudoku.solver import Solver

BEAM = 8


def run(quick: bool = False) -> dict:
    """Run the benchmark (``quick``: n = 3, 6, 10, fewer players, a smaller grid)."""
    from coachbot.mind.hmm import warm_up

    warm_up()  # pomegranate's import (seconds) is not part of any per-move time
    family_log_likelihoods(np.zeros((2, 8)))
    ns = (3, 6, 10) if quick else tuple(range(3, 11))
    players = 2 if quick else 12
    side = 8 if quick else 10
    rng = np.random.default_rng(0)
    rows: list[dict] = []
    for n in ns:
        rows += _grid_rows(n, players, side, rng)
    for n in ns:
        rows += _sudoku_rows(n, players, rng)
    target = [r for r in rows if r["factors"] == 10 and r["method"].startswith("pruned")]
    notes = [f"{'quick smoke run' if quick else 'full run'}: {players} simulated players per n; beam width {BEAM}"]
    for r in target:
        notes.append(f"n=10 {r['domain']}: pruned {1000 * r['seconds']:.1f} ms/move (target < 50 ms), "
                     f"top-1 agreement {100 * r['agreement']:.1f}% (target >= 95%)")
    return {"benchmark": "rare", "settings": {"factors": list(ns), "players": players, "grid": f"{side}x{side}",
                                             "beam": BEAM, "beta": 1.0},
            "rows": rows, "notes": notes}


# ----------------------------------------------------------------------------- gridworlds
def _grid_domain(n: int, side: int, rng: np.random.Generator) -> tuple[GridHypotheses, int]:
    start = (side - 1, side // 2)
    cells = [(r, c) for r in range(side) for c in range(side) if (r, c) != start]
    chosen = [cells[i] for i in rng.choice(len(cells), n, replace=False)]
    terminal = np.zeros((side, side), bool)
    fe = np.zeros((n, side * side))
    for i, cell in enumerate(chosen):
        goal = i % 2 == 0
        if goal:
            terminal[cell] = True
        fe[i, cell[0] * side + cell[1]] = rng.uniform(20, 100) if goal else -rng.uniform(10, 50)
    g = grid_mdp(np.ones((side, side), bool), terminal=terminal, step_reward=-1.0, slip=0.0, gamma=0.95)
    return GridHypotheses(g, fe, -1.0, beta=1.0, tol=1e-5), g.state_of(start)


def _grid_rows(n: int, players: int, side: int, rng: np.random.Generator) -> list[dict]:
    hyps, start = _grid_domain(n, side, rng)
    size = 1 << n
    t0 = time.perf_counter()
    all_lp = hyps.log_policies(np.arange(size))
    precompute = time.perf_counter() - t0
    mdp = hyps.grid.mdp
    trajectories = []
    for _ in range(players):
        truth = (size - 1) & ~(1 << int(rng.integers(n)))
        s, moves = start, []
        for _ in range(25):
            if mdp.terminal[s]:
                break
            p = np.exp(all_lp[truth, s])
            a = int(rng.choice(len(p), p=p / p.sum()))
            nxt, _, _ = mdp_step(mdp, s, a, rng)
            moves.append((s, nxt))
            s = nxt
        trajectories.append(moves)
    fresh = GridHypotheses(hyps.grid, hyps.factor_enter, -1.0, beta=1.0, tol=1e-5)

    def emissions_for(cache: GridHypotheses, moves):
        def fn(hs: np.ndarray, steps: range) -> np.ndarray:
            lp = cache.log_policies(hs)
            out = np.empty((len(steps), len(hs)))
            for j, t in enumerate(steps):
                s, nxt = moves[t]
                out[j] = np.log(np.exp(lp[:, s, :]) @ cache._next_prob[:, s, nxt])
            return out
        return fn

    return _compare("gridworld", n, trajectories, lambda moves: emissions_for(hyps, moves),
                    lambda moves: emissions_for(fresh, moves), precompute, fresh, size)


# ----------------------------------------------------------------------------- Sudoku
def _sudoku_factors(n: int) -> tuple[SudokuFactor, ...]:
    base = load_sudoku(domains_dir() / "sudoku" / "thesis.toml").factors
    extra = [("column", "column_unique", 10.0, -1), ("knight", "knight_distinct", 10.0, -1),
             ("likes-red", "prefer_colour", 2.0, 0), ("likes-blue", "prefer_colour", 2.0, 4),
             ("dislikes-green", "prefer_colour", -2.0, 3), ("likes-yellow", "prefer_colour", 2.0, 2),
             ("dislikes-purple", "prefer_colour", -2.0, 5)]
    out = list(base[:3])
    for fid, kind, w, colour in extra[:max(0, n - 3)]:
        out.append(SudokuFactor(Factor(fid, fid, fid, imagined=True), kind, w, colour))
    return tuple(out[:n])


def _sudoku_rows(n: int, players: int, rng: np.random.Generator) -> list[dict]:
    domain = load_sudoku(domains_dir() / "sudoku" / "thesis.toml")
    factors = _sudoku_factors(n)
    size = 1 << n
    real = [i for i, f in enumerate(factors) if not f.factor.imagined]
    trajectories = []
    for _ in range(players):
        truth = sum(1 << i for i in real) & ~(1 << real[int(rng.integers(len(real)))])
        if n > 3 and rng.random() < 0.5:  # some players also hold an imagined factor
            truth |= 1 << int(rng.integers(3, n))
        solver = Solver()
        pol = SudokuPolicies(factors, beta=1.0, solver=solver)
        game = SudokuGame(domain, solver)
        moves, excluded = [], set()
        # As under a coach that interrupts: a staged block that would doom the board is observed,
        # then put back and not picked again for that cell.
        while not game.finished and game.human_cell is not None and len(moves) < 30:
            index = game.human_cell
            lp = pol.log_policies(game.board, index, np.array([truth]), frozenset(excluded))[0]
            p = np.exp(lp)
            colour = int(rng.choice(6, p=p / p.sum()))
            moves.append((game.board, index, colour, frozenset(excluded)))
            if pol.doomed(game.board, index)[colour] and len(excluded) < 4:
                excluded.add(colour)
                continue
            excluded.clear()
            game.stage(colour)
            game.place()
            if not game.finished:
                game.robot_move(rng)
        trajectories.append(moves)
    def emissions_for(moves):
        pol = SudokuPolicies(factors, beta=1.0, solver=Solver())  # each method its own (cold) solver cache

        def fn(hs: np.ndarray, steps: range) -> np.ndarray:
            return np.stack([pol.log_policies(moves[t][0], moves[t][1], hs, moves[t][3])[:, moves[t][2]]
                             for t in steps])
        return fn

    return _compare("sudoku", n, trajectories, emissions_for, emissions_for, 0.0, None, size)


# ----------------------------------------------------------------------------- side by side
def _compare(domain: str, n: int, trajectories, exact_emissions, pruned_emissions, precompute: float,
             lazy: GridHypotheses | None, size: int) -> list[dict]:
    beam_name = f"pruned-top{BEAM}"
    times: dict[str, list[float]] = {"exact": [], "exact-pomegranate": [], beam_name: []}
    agree = {k: 0 for k in times}
    counted = {"pruned": 0}
    total = 0
    all_hs = np.arange(size)
    for moves in trajectories:
        ex_fn, pr_raw = exact_emissions(moves), pruned_emissions(moves)

        def pr_fn(hs, steps, _raw=pr_raw):
            counted["pruned"] += len(hs) * len(steps)
            return _raw(hs, steps)

        flt = ComprehensionFilter(n)
        beam = BeamBelief(n, BEAM, pr_fn, start=(size - 1, 0))  # search from both ends of the lattice
        history = []
        for t in range(len(moves)):
            t0 = time.perf_counter()
            e = ex_fn(all_hs, range(t, t + 1))[0]
            t_emit = time.perf_counter() - t0
            t0 = time.perf_counter()
            flt.observe(e)
            times["exact"].append(t_emit + time.perf_counter() - t0)
            history.append(e)
            t0 = time.perf_counter()
            ll = family_log_likelihoods(np.stack(history))
            times["exact-pomegranate"].append(t_emit + time.perf_counter() - t0)
            t0 = time.perf_counter()
            beam.observe()
            times[beam_name].append(time.perf_counter() - t0)
            exact = flt.static_log_likelihoods()
            best = exact.max()
            agree["exact"] += 1
            agree["exact-pomegranate"] += int(exact[int(np.argmax(ll))] >= best - 1e-3)  # float32
            agree[beam_name] += int(exact[beam.top()[0]] >= best - 1e-9)
            total += 1
    rows = []
    base = None
    for method, ts in times.items():
        pre = precompute if method.startswith("exact") else 0.0
        amortised = (pre + float(np.sum(ts))) / max(total, 1)
        base = amortised if base is None else base
        emissions = counted["pruned"] if method == beam_name else size * total
        policies = (lazy.solved if method == beam_name else size) if lazy is not None else None
        rows.append({"domain": domain, "method": method, "factors": n, "hypotheses": size,
                     "seconds": round(float(np.median(ts)) if ts else 0.0, 6),
                     "precompute_seconds": round(pre, 4), "amortised_seconds": round(amortised, 6),
                     "speedup": round(base / amortised, 2) if amortised > 0 else None,
                     "agreement": round(agree[method] / max(total, 1), 4), "moves": total,
                     "emissions": emissions, "policies": policies})
    return rows
