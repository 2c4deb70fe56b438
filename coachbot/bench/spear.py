"""``coachbot bench spear``: SPEAR-IP's runtime, and SPEAR-IP against Quine-McCluskey.

(a) Runtime against predicate count (thesis Fig. 3.12): 100, 1,000 and 10,000 predicates on
generated 40x40 and 80x80 buildings. The predicates are the building predicates (rooms, hallways,
halves, quadrants, near each exit) topped up with random n-spheres to the count. Two instances per
map and count:

- ``fire-regions``: S-bar = the fire cells and every cell of the regions they are in (what
  Algorithm 2 flags when the evacuee's route runs into those rooms), minus the desired path;
  O-bar = the optimal path from the start (``most_likely_rollout`` of value iteration's policy).
  Whether a cover can keep off the path depends on the predicates: case 1 or case 3.
- ``path-crossing``: the same plus the first region the path runs through, so every cover must
  overlap the path: case 3.

Methods: ``spear-ip-highs`` / ``spear-ip-cbc`` (:func:`solve_spear_ip`, sparse build; seconds =
the whole call: U, V, weights, PuLP model, solve), ``greedy`` (:func:`greedy_cover`),
``evaluate-predicates`` (building the state-by-predicate matrix, once per domain), and the
build-only baselines ``pulp-dense-build`` (the model written literally over dense U and V, one
term per matrix cell) and ``pulp-sparse-build`` (the sparse build over all predicates, without
SPEAR-IP's two exact reductions) at up to 1,000 predicates (and 10,000 on the 40x40 map).
Four harder covers follow, for the choice of solver: 5,000 random spheres on an open 60x60 grid
with a random 20% of the cells as S-bar (``random-N``).

(b) SPEAR-IP against QM at 6, 8, 10 and 12 base predicates on one 40x40 map, same S-bar, ratio
taken in the same run. SPEAR-IP's seconds include building the composite predicates (the power
set of the base predicates, the thesis's 2^n - 1) from the base matrix. QM runs in a worker
process with a bound; past it the row says ">bound".
"""

from __future__ import annotations

import statistics
import time
from typing import Any

import numpy as np

from coachbot.bench.timing import median_seconds
from coachbot.dialogue.templates import spear_templates
from coachbot.explain.predicates import PredicateSet, building_predicates, combine, sphere_predicates, with_composites
from coachbot.explain.qm import qm_minimise
from coachbot.explain.spear_ip import greedy_cover, solve_spear_ip
from coachbot.planning import most_likely_rollout, value_iteration
from coachbot.sim.evacuation.building import Building, parse_building
from coachbot.sim.evacuation.generate import generate_building
from coachbot.sim.evacuation.world import EvacuationWorld

L = 1e4
#: (size, rooms, hallways, exits, fires) per map, after the thesis's 40x40 example (10 rooms, 40 hallways, 5 exits).
MAPS = {40: (40, 10, 40, 5, 6), 80: (80, 24, 120, 6, 10), 25: (25, 4, 12, 3, 3)}
COUNTS = (100, 1_000, 10_000)
QM_BASES = (6, 8, 10, 12)
QM_BOUND = 120.0
SEED = 2024


class Instance:
    """A generated building with its S-bar variants and O-bar."""

    def __init__(self, size: int, seed: int):
        h, rooms, halls, exits, fires = MAPS[size]
        text = generate_building(np.random.default_rng(seed), height=h, width=h, rooms=rooms, hallways=halls,
                                 exits=exits, fires=fires)
        self.building: Building = parse_building(text, f"<generated {h}x{h} seed {seed}>")
        self.world = EvacuationWorld(self.building)
        self.grid = self.world.grid
        policy = value_iteration(self.grid.mdp).policy
        start = self.grid.state_of(self.building.start)
        self.path = np.array(sorted(set(most_likely_rollout(self.grid.mdp, policy, start,
                                                            max_steps=self.building.dynamics.max_steps).states)))
        b, g = self.building, self.grid
        fire_regions = {r.id for c in b.fires for r in b.regions_of(c)}
        hot = {g.state_of(c) for c in b.fires}
        for r in b.regions:
            if r.id in fire_regions:
                hot |= {g.state_of(c) for c in r.cells}
        on_path = set(self.path.tolist())
        self.targets = {"fire-regions": np.array(sorted(hot - on_path))}
        crossed = next((r for s in most_likely_rollout(g.mdp, policy, start, max_steps=b.dynamics.max_steps).states
                        for r in b.regions_of(g.cell_of(s)) if r.id not in fire_regions), None)
        if crossed is not None:
            self.targets["path-crossing"] = np.array(sorted((hot - on_path) | {g.state_of(c) for c in crossed.cells}))

    @property
    def states(self) -> int:
        return self.grid.mdp.n_states


def predicates_for(inst: Instance, count: int, seed: int) -> PredicateSet:
    """Building predicates plus random spheres up to ``count`` (or the first ``count`` building ones)."""
    base = building_predicates(inst.building, inst.grid, templates=spear_templates())
    if count <= len(base):
        return base.subset(range(count))
    return combine(base, sphere_predicates(inst.grid.cells, count - len(base), np.random.default_rng(seed),
                                           templates=spear_templates()))


def _var(pulp, prob, name: str):
    """A binary variable (``prob.add_variable`` from PuLP 3.3 on, ``LpVariable`` before)."""
    if hasattr(prob, "add_variable"):
        return prob.add_variable(name, 0, 1, pulp.LpBinary)
    return pulp.LpVariable(name, 0, 1, pulp.LpBinary)


def dense_build(ps: PredicateSet, targets, avoid, L: float = L):
    """The baseline: SPEAR-IP written literally over dense 0/1 matrices, one term per cell."""
    import pulp

    u = ps.matrix[targets].toarray().astype(int)
    v = ps.matrix[avoid].toarray().astype(int)
    c = ps.costs
    n = len(ps)
    prob = pulp.LpProblem("spear_ip_dense", pulp.LpMinimize)
    x = [_var(pulp, prob, f"x{j}") for j in range(n)]
    prob += pulp.lpSum(c[j] * x[j] for j in range(n)) + L * pulp.lpSum(
        v[k, j] * x[j] for k in range(v.shape[0]) for j in range(n))
    for i in range(u.shape[0]):
        prob += pulp.lpSum(u[i, j] * x[j] for j in range(n)) >= 1
    return prob


def sparse_build(ps: PredicateSet, targets, avoid, L: float = L):
    """SPEAR-IP's sparse build over every predicate and every target (no reductions), for comparison."""
    import pulp

    m = ps.matrix.tocsr()
    u, overlaps = m[targets], np.asarray(m[avoid].sum(axis=0)).ravel()
    w = ps.costs + L * overlaps
    prob = pulp.LpProblem("spear_ip_sparse", pulp.LpMinimize)
    x = [_var(pulp, prob, f"x{j}") for j in range(len(ps))]
    prob.setObjective(pulp.LpAffineExpression([(x[j], float(w[j])) for j in range(len(ps))]))
    for i in range(u.shape[0]):
        row = u.indices[u.indptr[i]:u.indptr[i + 1]].tolist()
        prob.addConstraint(pulp.LpConstraint(pulp.LpAffineExpression([(x[j], 1) for j in row]),
                                             pulp.LpConstraintGE, rhs=1), name=f"cover{i}")
    return prob


def _cover_row(method: str, fn, repeats: int, base: dict) -> dict[str, Any]:
    walls, results = [], []
    for _ in range(max(1, repeats)):
        t0 = time.perf_counter()
        results.append(fn())
        walls.append(time.perf_counter() - t0)
    r = results[-1]
    return {**base, "method": method, "case": r.case, "seconds": statistics.median(walls),
            "build_seconds": statistics.median(x.build_seconds for x in results),
            "solve_seconds": statistics.median(x.solve_seconds for x in results),
            "_objective": r.objective}


def runtime_rows(sizes, counts, repeats: int, dense_max: dict[int, int], notes: list[str]) -> list[dict[str, Any]]:
    """Part (a)."""
    rows: list[dict[str, Any]] = []
    for size in sizes:
        inst = Instance(size, SEED + size)
        notes.append(f"(a) {size}x{size} map: {inst.states} states, {len(inst.building.regions)} regions, "
                     f"{len(inst.building.fires)} fires; O-bar = {len(inst.path)} path states.")
        for count in counts:
            seconds, ps = median_seconds(lambda: predicates_for(inst, count, SEED), repeats)
            rows.append({"method": "evaluate-predicates", "map": f"{size}x{size}", "predicates": len(ps),
                         "states": inst.states, "seconds": seconds})
            for kind, targets in inst.targets.items():
                base = {"map": f"{size}x{size}", "instance": kind, "predicates": len(ps), "states": inst.states,
                        "targets": len(targets)}
                by: dict[str, dict] = {}
                for method, fn in (
                    ("spear-ip-highs", lambda: solve_spear_ip(ps, targets, inst.path, ps.costs, L=L, solver="highs")),
                    ("spear-ip-cbc", lambda: solve_spear_ip(ps, targets, inst.path, ps.costs, L=L, solver="cbc")),
                    ("greedy", lambda: greedy_cover(ps, targets, inst.path, ps.costs, L=L)),
                ):
                    by[method] = _cover_row(method, fn, repeats, base)
                    rows.append(by[method])
                objective = {m: by[m].pop("_objective") for m in by}
                h, c = by["spear-ip-highs"], by["spear-ip-cbc"]
                if objective["spear-ip-highs"] != objective["spear-ip-cbc"]:
                    raise AssertionError(f"HiGHS and CBC disagree on the optimum: {objective}")
                if objective["spear-ip-highs"]:
                    by["greedy"]["ratio"] = objective["greedy"] / objective["spear-ip-highs"]
                if len(ps) <= dense_max.get(size, 0):
                    reps = 1 if len(ps) > 1_000 else repeats
                    d_s, _ = median_seconds(lambda: dense_build(ps, targets, inst.path), reps)
                    s_s, _ = median_seconds(lambda: sparse_build(ps, targets, inst.path), repeats)
                    ours = min(h["build_seconds"], c["build_seconds"])
                    rows.append({**base, "method": "pulp-sparse-build", "seconds": s_s, "build_seconds": s_s,
                                 "ratio": d_s / s_s})
                    rows.append({**base, "method": "pulp-dense-build", "seconds": d_s, "build_seconds": d_s,
                                 "ratio": d_s / ours})
    return rows


def stress_rows(repeats: int, seeds=range(4), side: int = 60, count: int = 5_000) -> list[dict[str, Any]]:
    """Harder covers for the solver choice: random spheres ("non-tailored language"), random targets.

    An open ``side`` x ``side`` grid, ``count`` spheres of radius 1-4, a random 20% of the cells as
    S-bar and every 37th other cell as O-bar: many overlapping candidates per target, so the MILP
    needs real branching, unlike the building instances, which presolve to almost nothing.
    """
    rows = []
    for seed in seeds:
        rng = np.random.default_rng(seed)
        ps = sphere_predicates(np.argwhere(np.ones((side, side), bool)), count, rng, radius_range=(1.0, 4.0),
                               templates=spear_templates())
        targets = np.flatnonzero(rng.random(ps.n_states) < 0.2)
        avoid = np.setdiff1d(np.arange(0, ps.n_states, 37), targets)
        base = {"map": f"{side}x{side} open", "instance": f"random-{seed}", "predicates": len(ps),
                "states": ps.n_states, "targets": len(targets)}
        group, objective = [], {}
        for method, fn in (
            ("spear-ip-highs", lambda: solve_spear_ip(ps, targets, avoid, ps.costs, L=L, solver="highs")),
            ("spear-ip-cbc", lambda: solve_spear_ip(ps, targets, avoid, ps.costs, L=L, solver="cbc")),
            ("greedy", lambda: greedy_cover(ps, targets, avoid, ps.costs, L=L)),
        ):
            row = _cover_row(method, fn, repeats, base)
            objective[method] = row.pop("_objective")
            group.append(row)
        group[2]["ratio"] = objective["greedy"] / objective["spear-ip-highs"]
        group[1]["ratio"] = group[1]["seconds"] / group[0]["seconds"]  # CBC / HiGHS
        rows += group
    ratios = np.array([r["ratio"] for r in rows if r["method"] == "spear-ip-cbc"])
    rows[0]["_note"] = (f"(a) CBC / HiGHS seconds on the {len(ratios)} random-sphere instances: geometric mean "
                        f"{float(np.exp(np.log(ratios).mean())):.2f}, range {ratios.min():.2f}-{ratios.max():.2f}.")
    return rows


def qm_rows(bases, repeats: int, bound: float, notes: list[str], size: int = 40) -> list[dict[str, Any]]:
    """Part (b)."""
    inst = Instance(size, SEED + size)
    full = building_predicates(inst.building, inst.grid, templates=spear_templates())
    targets = inst.targets["fire-regions"]
    order = _qm_order(inst, full)
    rows: list[dict[str, Any]] = []
    for n in bases:
        base = full.subset(order[:n])

        def spear():
            ps = with_composites(base, max_size=n, templates=spear_templates())
            return ps, solve_spear_ip(ps, targets, inst.path, ps.costs, L=L)

        s_s, (ps, cover) = median_seconds(spear, repeats)
        claimed = ps.union(cover.selected)
        common = {"base_predicates": n, "states": inst.states, "targets": len(targets)}
        rows.append({**common, "method": "spear-ip", "predicates": len(ps), "seconds": s_s, "case": cover.case})
        said = [f"(b) n={n}: spear-ip covers with {len(cover.selected)} predicates, over/understatement "
                f"{len(set(claimed) - set(targets.tolist()))}/{len(set(targets.tolist()) - set(claimed))}"]
        qm_times, result = [], None
        for _ in range(1 if n >= 10 else max(1, repeats)):
            result = qm_minimise(base, targets, time_limit=bound, templates=spear_templates())
            qm_times.append(result.seconds)
            if not result.finished:
                break
        row = {**common, "method": "quine-mccluskey", "predicates": n}
        if result.finished:
            q_s = statistics.median(qm_times)
            row.update(seconds=q_s, ratio=q_s / s_s)
            said.append(f"QM gives {len(result.terms)} terms, over/understatement "
                        f"{len(set(result.states) - set(targets.tolist()))}/{len(set(targets.tolist()) - set(result.states))}"
                        f" ({result.dontcares} don't-cares)")
        else:
            row.update(seconds=f">{bound:g}", ratio=f">{bound / s_s:.0f}")
            said.append(f"QM did not finish within {bound:g} s ({result.dontcares} don't-cares)")
        notes.append("; ".join(said) + ".")
        rows.append(row)
    return rows


def _qm_order(inst: Instance, full: PredicateSet) -> list[int]:
    """Base predicates for (b), most useful first: the fire regions, halves, quadrants, exits, the rest."""
    fire_regions = {f"{r.kind}:{r.id}" for c in inst.building.fires for r in inst.building.regions_of(c)}
    rank = {"half": 1, "quadrant": 2, "near_exit": 3}
    keyed = [(0 if p.id in fire_regions else rank.get(p.kind, 4), j) for j, p in enumerate(full.predicates)]
    return [j for _, j in sorted(keyed)]


def run(*, quick: bool = False) -> dict[str, Any]:
    """Run (a), (b) and (c); ``quick`` is a smoke test (one 25x25 map, 100 and 1,000 predicates, QM at 6
    and 8, 5 reward episodes per variant)."""
    return run_parts(quick=quick, reward=True)


def run_parts(*, quick: bool = False, reward: bool = True) -> dict[str, Any]:
    """:func:`run`; without ``reward``, parts (a) and (b) only (``coachbot figures``' Fig. 3.12)."""
    from coachbot.bench.spear_reward import NOTES as reward_notes
    from coachbot.bench.spear_reward import rows as reward_rows

    if quick:
        sizes, counts, repeats, dense, bases, bound, qm_size = (25,), (100, 1_000), 1, {25: 100}, (6, 8), 20.0, 25
    else:
        sizes, counts, repeats, dense, bases, bound, qm_size = ((40, 80), COUNTS, 5, {40: 10_000, 80: 1_000}, QM_BASES,
                                                                QM_BOUND, 40)
    solve_spear_ip(np.eye(2, dtype=bool), [0], [], [1.0, 1.0], solver="highs")  # warm up imports
    solve_spear_ip(np.eye(2, dtype=bool), [0], [], [1.0, 1.0], solver="cbc")
    found: list[str] = []
    rows = runtime_rows(sizes, counts, repeats, dense, found)
    found += _summary(rows)
    if not quick:
        stress = stress_rows(3)
        found.append(stress[0].pop("_note"))
        rows += stress
    rows += qm_rows(bases, repeats, bound, found, qm_size)
    if reward:
        rows += reward_rows(quick=quick)
    notes = found + [
        "(a) seconds = median wall time of the whole call; spear-ip build_seconds/solve_seconds are its parts.",
        "(a) S-bar: fire cells + the cells of their regions, minus the optimal path (fire-regions); plus the "
        "first region on the path (path-crossing, always case 3). O-bar: the optimal path from the start.",
        "(a) pulp-dense-build ratio = dense build / SPEAR-IP's sparse build (with its exact reductions); "
        "pulp-sparse-build ratio = dense build / sparse build over all predicates and targets.",
        "(a) greedy ratio = greedy objective / optimum. On the 60x60 open random-N instances (harder covers: "
        "5,000 random spheres, a random 20% S-bar) spear-ip-cbc's ratio = CBC seconds / HiGHS seconds.",
        f"(b) spear-ip seconds include building the composites (power set of the base predicates); "
        f"quine-mccluskey = sympy SOPform with don't-cares, in a worker process, bound {bound:g} s; "
        "ratio = QM seconds / SPEAR-IP seconds, same run.",
        *(reward_notes if reward else []),
    ]
    return {"benchmark": "spear", "settings": {"L": L, "repeats": repeats, "seed": SEED, "quick": quick},
            "rows": _ordered(rows), "notes": notes}


def _summary(rows: list[dict[str, Any]]) -> list[str]:
    """HiGHS against CBC over all (a) instances, and the largest count's end-to-end time."""
    key = lambda r: (r["map"], r["instance"], r["predicates"])  # noqa: E731
    highs = {key(r): r["seconds"] for r in rows if r["method"] == "spear-ip-highs"}
    cbc = {key(r): r["seconds"] for r in rows if r["method"] == "spear-ip-cbc"}
    if not highs:
        return []
    ratios = np.array([cbc[k] / highs[k] for k in highs])
    top = max(r["predicates"] for r in rows if r["method"] == "spear-ip-highs")
    evaluate = {r["map"]: r["seconds"] for r in rows if r["method"] == "evaluate-predicates" and r["predicates"] == top}
    worst = max(evaluate[k[0]] + v for k, v in highs.items() if k[2] == top)
    by_case: dict[int, list[str]] = {}
    for r in rows:
        if r["method"] == "spear-ip-highs":
            by_case.setdefault(r["case"], []).append(f"{r['map']} {r['instance']} {r['predicates']}: {r['seconds']:.3f} s")
    cases = [f"(a) case {c} instances (HiGHS): " + "; ".join(v) + "." for c, v in sorted(by_case.items())]
    return cases + [
        f"(a) CBC / HiGHS seconds on the {len(ratios)} building instances: geometric mean "
        f"{float(np.exp(np.log(ratios).mean())):.2f}, range {ratios.min():.2f}-{ratios.max():.2f}.",
        f"(a) {top} predicates end to end (evaluate the predicates + SPEAR-IP with HiGHS): at most {worst:.3f} s."]


COLUMNS = ("method", "map", "instance", "predicates", "base_predicates", "states", "targets", "case", "seconds",
           "build_seconds", "solve_seconds", "ratio")


def _ordered(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Rows with keys in :data:`COLUMNS` order; the first row names every column so tables line up."""
    out = [{k: r[k] for k in COLUMNS if k in r} | {k: v for k, v in r.items() if k not in COLUMNS} for r in rows]
    if out:
        out[0] = {k: out[0].get(k) for k in COLUMNS} | out[0]
    return out
