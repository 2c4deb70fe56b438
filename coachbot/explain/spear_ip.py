"""SPEAR-IP (thesis Eq. 3.1-3.4): the cheapest predicate cover of S-bar that keeps off the path.

    min  sum_j c_j x_j + L * sum_k sum_j v_kj x_j
    s.t. sum_j u_ij x_j >= 1  for every target state s_i in S-bar,   x_j in {0, 1}

U and V are the rows of the state-by-predicate matrix for the targets (S-bar) and for the desired
path (O-bar). The model is built from the sparse matrices: the L term is pre-summed into one
weight per predicate, ``c + L * (column sums of V)``, and each cover constraint sums only the
predicates that cover that state. Two exact reductions keep the model small: a predicate that
covers no target is 0 in every optimum (its weight is > 0), so it gets no variable, and targets
covered by the same predicates give one constraint.

The three cases: 1, a cover with objective < L; 2, no cover (some target is covered by no
predicate, found before solving); 3, a cover with objective >= L (it must overlap the path), which
sends Algorithm 2 round its re-penalise-and-retry loop.

Example (six states in a line, four predicates; the path is state 5):
    >>> import numpy as np, scipy.sparse as sp
    >>> m = sp.csc_matrix(np.array([[1,0,0,0],[1,1,0,0],[0,1,0,0],[0,1,1,0],[0,0,1,0],[0,0,1,1]], bool))
    >>> r = greedy_cover(m, targets=[0, 1, 2, 3], avoid=[5], costs=[1.0, 1.0, 1.0, 1.0])
    >>> r.selected, r.case, r.overlap
    ((0, 1), 1, 0)
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from coachbot.errors import SolverFailed

#: Solver names ``solve_spear_ip`` accepts.
SOLVERS = ("auto", "highs", "cbc")
#: What "auto" means when HiGHS is importable (see docs/spear.md for the measurements behind it).
AUTO_ORDER = ("highs", "cbc")


@dataclass(frozen=True)
class CoverResult:
    """A SPEAR-IP solution.

    Attributes:
        selected: Predicate columns in the cover, sorted.
        objective: Eq. 3.1 at the cover, or None when no cover exists (case 2).
        cost: Sum of the selected predicates' costs.
        overlap: sum_k sum_j v_kj x_j, the (path state, predicate) incidences of the cover.
        case: 1 low-cost cover (objective < L), 2 no cover, 3 cover with objective >= L.
        approximate: True for a time-out incumbent or a greedy cover (no optimality proof).
        solver: ``"highs"``, ``"cbc"`` or ``"greedy"``.
        status: The solver's status in words.
        build_seconds: Time to build the model (U, V, weights and the PuLP problem).
        solve_seconds: Time in the solver.
    """

    selected: tuple[int, ...]
    objective: float | None
    cost: float
    overlap: int
    case: int
    approximate: bool
    solver: str
    status: str
    build_seconds: float
    solve_seconds: float
    uncovered: tuple[int, ...] = ()  # case 2: the target states no predicate covers


@dataclass(frozen=True, eq=False)
class _Instance:
    targets: np.ndarray
    u: sp.csr_matrix  # targets x predicates
    weights: np.ndarray  # c_j + L * overlap_j
    costs: np.ndarray
    overlaps: np.ndarray  # column sums of V
    uncovered: np.ndarray  # target states covered by no predicate
    L: float


def _instance(matrix, targets, avoid, costs, L: float) -> _Instance:
    if hasattr(matrix, "by_state"):  # a PredicateSet: its cached CSR form
        m = matrix.by_state()
    else:
        m = sp.csr_matrix(matrix, dtype=bool)
    n_states, n_preds = m.shape
    costs = np.asarray(costs, dtype=float).ravel()
    if costs.shape != (n_preds,):
        raise ValueError(f"costs has {costs.size} entries for {n_preds} predicates")
    if not np.all(np.isfinite(costs)) or np.any(costs <= 0):
        raise ValueError("every predicate cost must be finite and > 0 (thesis 3.2.4.3: c_j != 0)")
    if not (np.isfinite(L) and L > 0):
        raise ValueError(f"L must be a finite number > 0, got {L!r}")
    t = _states(targets, n_states, "targets")
    o = _states(avoid, n_states, "avoid")
    u = m[t]
    overlaps = np.asarray(m[o].sum(axis=0), dtype=np.int64).ravel() if len(o) else np.zeros(n_preds, np.int64)
    uncovered = t[np.diff(u.indptr) == 0]
    return _Instance(t, u, costs + L * overlaps, costs, overlaps, uncovered, float(L))


def _states(states, n_states: int, name: str) -> np.ndarray:
    s = np.unique(np.asarray(list(states) if not isinstance(states, np.ndarray) else states, dtype=np.int64))
    if len(s) and (s[0] < 0 or s[-1] >= n_states):
        raise ValueError(f"{name} has state {int(s[0] if s[0] < 0 else s[-1])} outside 0..{n_states - 1}")
    return s


def _result(inst: _Instance, selected, *, approximate: bool, solver: str, status: str,
            build: float, solve: float) -> CoverResult:
    sel = tuple(sorted(int(j) for j in selected))
    cost = float(inst.costs[list(sel)].sum()) if sel else 0.0
    overlap = int(inst.overlaps[list(sel)].sum()) if sel else 0
    objective = cost + inst.L * overlap
    return CoverResult(sel, objective, cost, overlap, 1 if objective < inst.L else 3, approximate, solver, status,
                       build, solve)


def _trivial(inst: _Instance, solver: str, build: float) -> CoverResult | None:
    """The empty cover (no targets) or case 2 (a target no predicate covers), else None."""
    if not len(inst.targets):
        return CoverResult((), 0.0, 0.0, 0, 1, False, solver, "no targets: empty cover", build, 0.0)
    if len(inst.uncovered):
        n = len(inst.uncovered)
        return CoverResult((), None, 0.0, 0, 2, False, solver,
                           f"no cover: {n} target state{'s' if n != 1 else ''} covered by no predicate", build, 0.0,
                           tuple(int(s) for s in inst.uncovered))
    return None


def _covers(inst: _Instance, selected) -> bool:
    chosen = np.zeros(inst.u.shape[1], dtype=bool)
    chosen[list(selected)] = True
    row = np.repeat(np.arange(inst.u.shape[0]), np.diff(inst.u.indptr))  # the row of each nonzero
    hit = np.bincount(row, weights=chosen[inst.u.indices], minlength=inst.u.shape[0])
    return bool(np.all(hit > 0))


def greedy_cover(matrix, targets, avoid, costs, *, L: float = 1e4) -> CoverResult:
    """Weighted greedy set cover on SPEAR-IP's objective, then redundant predicates dropped.

    Each round takes the predicate with the lowest weight per newly covered target, where the
    weight is ``c_j + L * overlap_j`` as in Eq. 3.1; afterwards any chosen predicate whose targets
    are all covered by the others is removed (heaviest first). No optimality proof, so the result
    is marked approximate. Arguments as :func:`solve_spear_ip`.
    """
    t0 = time.perf_counter()
    inst = _instance(matrix, targets, avoid, costs, L)
    done = _trivial(inst, "greedy", time.perf_counter() - t0)
    if done is not None:
        return done
    uc = inst.u.tocsc()
    need = np.ones(uc.shape[0], dtype=bool)
    chosen: list[int] = []
    while need.any():
        gain = uc.T @ need.astype(np.int64)
        with np.errstate(divide="ignore"):
            ratio = np.where(gain > 0, inst.weights / np.maximum(gain, 1), np.inf)
        j = int(np.argmin(ratio))
        chosen.append(j)
        need[uc.indices[uc.indptr[j]:uc.indptr[j + 1]]] = False
    count = np.zeros(uc.shape[0], dtype=np.int64)
    for j in chosen:
        count[uc.indices[uc.indptr[j]:uc.indptr[j + 1]]] += 1
    keep = set(chosen)
    for j in sorted(chosen, key=lambda j: (-inst.weights[j], j)):
        rows = uc.indices[uc.indptr[j]:uc.indptr[j + 1]]
        if np.all(count[rows] >= 2):
            keep.discard(j)
            count[rows] -= 1
    elapsed = time.perf_counter() - t0
    return _result(inst, keep, approximate=True, solver="greedy", status="greedy cover (no optimality proof)",
                   build=0.0, solve=elapsed)


def solve_spear_ip(matrix, targets, avoid, costs, *, L: float = 1e4, time_limit: float = 10.0,
                   solver: str = "auto") -> CoverResult:
    """Solve SPEAR-IP exactly (Eq. 3.1-3.4) with PuLP.

    Args:
        matrix: The state-by-predicate matrix (a :class:`~coachbot.explain.predicates.PredicateSet`
            or any scipy sparse / numpy bool matrix of shape ``[n_states, n_predicates]``).
        targets: S-bar, state indices to cover (U = their rows).
        avoid: O-bar, the desired path's states (V = their rows).
        costs: c_j per predicate, all > 0.
        L: The overlap penalty; objective >= L means case 3.
        time_limit: Seconds for build plus solve. On timeout the solver's best incumbent is
            returned, or a greedy cover if it has none; either is marked ``approximate``.
        solver: ``"auto"`` (HiGHS through PuLP if highspy is installed, else CBC), ``"highs"``
            or ``"cbc"`` (bundled with PuLP).

    Raises:
        SolverFailed: Unknown solver name, the solver is missing, or it failed; the message has the fix.
        ValueError: Bad costs, L or state indices.

    Example:
        >>> import numpy as np, scipy.sparse as sp
        >>> m = sp.csc_matrix(np.array([[1,0,0,0],[1,1,0,0],[0,1,0,0],[0,1,1,0],[0,0,1,0],[0,0,1,1]], bool))
        >>> r = solve_spear_ip(m, [0, 1, 2, 3], [3], [1.0, 1.0, 1.0, 1.0])
        >>> r.selected, r.case, r.objective   # state 2 needs predicate 1, which covers path state 3
        ((0, 1), 3, 10002.0)
    """
    name = _solver_name(solver)
    t0 = time.perf_counter()
    inst = _instance(matrix, targets, avoid, costs, L)
    done = _trivial(inst, name, time.perf_counter() - t0)
    if done is not None:
        return done
    pulp = _pulp()
    cols, rows = _reduced(inst)
    prob = pulp.LpProblem("spear_ip", pulp.LpMinimize)
    # PuLP >= 3.3 owns variables through the problem (LpVariable(...) directly is deprecated).
    make = getattr(prob, "add_variable", None) or (lambda n, lo, hi, cat: pulp.LpVariable(n, lo, hi, cat))
    x = {j: make(f"x{j}", 0, 1, pulp.LpBinary) for j in cols.tolist()}
    prob.setObjective(pulp.LpAffineExpression([(x[j], float(inst.weights[j])) for j in cols.tolist()]))
    for r, row in enumerate(rows):
        prob.addConstraint(pulp.LpConstraint(pulp.LpAffineExpression([(x[j], 1) for j in row]),
                                             pulp.LpConstraintGE, rhs=1), name=f"cover{r}")
    build = time.perf_counter() - t0
    remaining = time_limit - build
    if remaining <= 0:
        g = greedy_cover(matrix, targets, avoid, costs, L=L)
        return _replace_times(g, build, g.solve_seconds, status=f"time limit {time_limit:g} s spent building; greedy cover")
    engine = _engine(pulp, name, remaining)
    t1 = time.perf_counter()
    try:
        prob.solve(engine)
    except pulp.PulpSolverError as exc:
        raise SolverFailed(f"{_LABEL[name]} failed on SPEAR-IP: {exc}. {_FIX[name]}") from exc
    solve = time.perf_counter() - t1
    has_solution = prob.sol_status in (pulp.LpSolutionOptimal, pulp.LpSolutionIntegerFeasible)
    chosen = [j for j, v in x.items() if v.varValue is not None and v.varValue > 0.5] if has_solution else []
    if has_solution and _covers(inst, chosen):
        proven = prob.sol_status == pulp.LpSolutionOptimal
        status = "optimal" if proven else f"time limit {time_limit:g} s: best incumbent"
        return _result(inst, chosen, approximate=not proven, solver=name, status=status, build=build, solve=solve)
    timed_out = solve >= 0.9 * remaining or _highs_timed_out(prob)
    if not timed_out:
        raise SolverFailed(f"{_LABEL[name]} returned no cover for a feasible SPEAR-IP (status "
                           f"{pulp.LpStatus.get(prob.status, prob.status)!r}). {_FIX[name]}")
    g = greedy_cover(matrix, targets, avoid, costs, L=L)
    return _replace_times(g, build, solve + g.solve_seconds,
                          status=f"time limit {time_limit:g} s with no incumbent: greedy cover")


def _reduced(inst: _Instance) -> tuple[np.ndarray, list[np.ndarray]]:
    """The columns that cover some target and the distinct cover constraints (exact reductions)."""
    u = inst.u
    cols = np.unique(u.indices)
    rows: dict[bytes, np.ndarray] = {}
    for i in range(u.shape[0]):
        row = u.indices[u.indptr[i]:u.indptr[i + 1]]
        rows.setdefault(row.tobytes(), row)
    return cols, [r.tolist() for r in rows.values()]


def _replace_times(r: CoverResult, build: float, solve: float, *, status: str) -> CoverResult:
    from dataclasses import replace

    return replace(r, build_seconds=build, solve_seconds=solve, status=status)


_LABEL = {"highs": "HiGHS", "cbc": "CBC"}
_FIX = {
    "highs": "Install HiGHS for PuLP with `pip install highspy`, or pass solver='cbc'.",
    "cbc": "PuLP's bundled CBC is missing or broken: reinstall pulp (`pip install --force-reinstall pulp`; "
           "from PuLP 4.0 on, `pip install pulp[cbc]`), or pass solver='highs'.",
}


def _pulp():
    try:
        import pulp
    except ImportError as exc:  # pragma: no cover - pulp is a dependency
        raise SolverFailed("PuLP is not installed: `pip install pulp` (SPEAR-IP needs it)") from exc
    return pulp


def _solver_name(solver: str) -> str:
    if solver not in SOLVERS:
        raise SolverFailed(f"unknown SPEAR-IP solver {solver!r}; use one of {', '.join(SOLVERS)}")
    if solver != "auto":
        return solver
    pulp = _pulp()
    for name in AUTO_ORDER:
        if _engine(pulp, name, 1.0, check=False).available():
            return name
    raise SolverFailed(f"no MILP solver for SPEAR-IP. {_FIX['cbc']}")


_BANNER_DONE = False


def _silence_highs_banner() -> None:
    """Make HiGHS's one-per-process start-up banner go to /dev/null instead of the terminal.

    highspy 1.16 prints "Running HiGHS ..." from C++ when the first ``Highs()`` object is made,
    before any option (``output_flag``) can be set, which would scribble over the TUI. So the
    first object is made once here with file descriptor 1 pointed at /dev/null for that moment.
    """
    global _BANNER_DONE
    if _BANNER_DONE:
        return
    _BANNER_DONE = True
    try:
        import highspy
    except ImportError:
        return
    import os
    import sys

    try:
        sys.stdout.flush()
        saved, devnull = os.dup(1), os.open(os.devnull, os.O_WRONLY)
    except (OSError, ValueError, AttributeError):  # no real stdout: nothing to protect
        highspy.Highs()
        return
    try:
        os.dup2(devnull, 1)
        highspy.Highs()
    finally:
        os.dup2(saved, 1)
        os.close(saved)
        os.close(devnull)


def _engine(pulp, name: str, time_limit: float, *, check: bool = True):
    if name == "highs":
        _silence_highs_banner()
        engine = pulp.HiGHS(msg=False, timeLimit=max(time_limit, 1e-3))
    else:
        import warnings

        with warnings.catch_warnings():  # PuLP 3.3 warns that the bundled CBC goes away in PuLP 4.0
            warnings.simplefilter("ignore", DeprecationWarning)
            engine = pulp.PULP_CBC_CMD(msg=False, timeLimit=max(time_limit, 1e-3))
    if check and not engine.available():
        raise SolverFailed(f"{_LABEL[name]} is not available to PuLP. {_FIX[name]}")
    return engine


def _highs_timed_out(prob) -> bool:
    model = getattr(prob, "solverModel", None)
    if model is None or not hasattr(model, "getModelStatus"):
        return False
    try:
        import highspy

        return model.getModelStatus() == highspy.HighsModelStatus.kTimeLimit
    except Exception:  # pragma: no cover - any highspy trouble means "not a time-out we can see"
        return False
