"""Hayes & Shah's exact baseline: Quine-McCluskey minimisation of S-bar over the base predicates.

Each state has a truth vector over the n base predicates. The minterms are the vectors of S-bar's
states, the maxterms those of the other states, and every one of the 2^n vectors no state has
(an unrealised predicate combination) is a don't-care. ``sympy.logic.boolalg.SOPform`` finds a
minimal sum of products; its prime-implicant step is exponential in n, which is what SPEAR-IP
(:mod:`.spear_ip`) avoids by pre-computing predicates over the states. A vector shared by a
target and a non-target state (a "conflict": no exact DNF exists) is kept as a minterm, so the
DNF still covers all of S-bar, like SPEAR-IP's hard cover constraint.

With ``time_limit`` the minimisation runs in a separate process (``multiprocessing``, spawn), so
the bound holds even inside sympy; ``seconds`` is measured around ``SOPform`` alone, in that
process, so the start-up of the worker is not counted.

Example:
    >>> import numpy as np
    >>> from coachbot.explain.predicates import Predicate, evaluate_predicates
    >>> ps = evaluate_predicates([
    ...     (Predicate("room:a", "room a", kind="room"), np.array([1, 1, 0, 0], bool)),
    ...     (Predicate("half:north", "the north half", kind="half"), np.array([1, 0, 1, 0], bool))])
    >>> from coachbot.explain.phrasing import Words
    >>> r = qm_minimise(ps, [0, 1, 2], templates=Words({"spear_or": "or", "spear_and": "and"}))
    >>> r.terms, r.text
    (((0,), (1,)), 'room a or the north half')
"""

from __future__ import annotations

import time
from collections.abc import Iterable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # pragma: no cover
    from coachbot.explain.phrasing import Phrasebook
    from coachbot.explain.predicates import PredicateSet

#: Above this many base predicates the 2^n don't-care list itself gets too big to hand to sympy.
MAX_BASE = 20
#: Seconds allowed for the worker process to start and import sympy before the clock starts.
STARTUP_SECONDS = 120.0


@dataclass(frozen=True)
class QMResult:
    """A Quine-McCluskey DNF over base predicates.

    Attributes:
        terms: The DNF's conjunctions; each literal is ``j`` (predicate j) or ``~j`` (not j).
            ``()`` is "false"; ``((),)`` is "true". Empty when not finished.
        text: The DNF in words (empty when not finished).
        seconds: Time in ``SOPform`` (``time_limit`` when it did not finish).
        finished: False if ``time_limit`` ran out first.
        states: The states the DNF is true in (empty when not finished).
        minterms, maxterms, dontcares: Sizes of the three vector sets given to SOPform.
        conflicts: Vectors shared by a target and a non-target state.
    """

    terms: tuple[tuple[int, ...], ...]
    text: str
    seconds: float
    finished: bool
    states: tuple[int, ...]
    minterms: int
    maxterms: int
    dontcares: int
    conflicts: int


def truth_codes(base: "PredicateSet") -> np.ndarray:
    """Each state's truth vector over the base predicates as an int, predicate 0 the highest bit.

    That is sympy's order for integer minterms (``ibin(code, n)``: first variable first).
    """
    n = len(base)
    bits = base.matrix.toarray().astype(np.int64)
    return bits @ (1 << np.arange(n - 1, -1, -1, dtype=np.int64)) if n else np.zeros(base.n_states, np.int64)


def qm_minimise(base: "PredicateSet", target_states: Iterable[int], *, dont_cares: bool = True,
                time_limit: float | None = None, templates: "Phrasebook") -> QMResult:
    """Minimise S-bar's DNF over ``base`` with Quine-McCluskey (sympy ``SOPform``).

    Args:
        base: The base predicates (n <= :data:`MAX_BASE`; composites make no sense here).
        target_states: S-bar.
        dont_cares: Treat unrealised predicate combinations as don't-cares (Hayes & Shah);
            False makes every vector that is not a minterm a 0.
        time_limit: Seconds for SOPform, enforced in a worker process; None runs it here.

    Raises:
        ValueError: More than :data:`MAX_BASE` base predicates.
    """
    from coachbot.explain.describe import render_dnf

    n = len(base)
    if n > MAX_BASE:
        raise ValueError(f"Quine-McCluskey over {n} base predicates needs 2^{n} don't-cares; at most {MAX_BASE}")
    codes = truth_codes(base)
    target = np.zeros(base.n_states, dtype=bool)
    target[np.asarray(sorted(set(map(int, target_states))), dtype=np.int64)] = True
    on = set(codes[target].tolist())
    off = set(codes[~target].tolist())
    conflicts = on & off
    minterms = sorted(on)
    maxterms = sorted(off - on)
    dcs = sorted(set(range(1 << n)) - on - off) if dont_cares else []
    if time_limit is None:
        terms, seconds = _minimise(n, minterms, dcs)
    else:
        outcome = _in_worker(n, minterms, dcs, float(time_limit))
        if outcome is None:
            return QMResult((), "", float(time_limit), False, (), len(minterms), len(maxterms), len(dcs), len(conflicts))
        terms, seconds = outcome
    bits = base.matrix.toarray()
    claimed = np.zeros(base.n_states, dtype=bool)
    for term in terms:
        hit = np.ones(base.n_states, dtype=bool)
        for lit in term:
            hit &= bits[:, lit] if lit >= 0 else ~bits[:, ~lit]
        claimed |= hit
    return QMResult(terms, render_dnf(base, terms, templates=templates) if terms else "", seconds, True,
                    tuple(int(s) for s in np.flatnonzero(claimed)), len(minterms), len(maxterms), len(dcs),
                    len(conflicts))


def _minimise(n: int, minterms: list[int], dontcares: list[int]) -> tuple[tuple[tuple[int, ...], ...], float]:
    """Run SOPform and turn its expression into literal tuples; return them and SOPform's seconds."""
    from sympy import And, Not, Or, symbols
    from sympy.logic.boolalg import BooleanFalse, BooleanTrue, SOPform

    syms = symbols(f"p0:{n}") if n else ()
    index = {s: j for j, s in enumerate(syms)}
    t0 = time.perf_counter()
    expr = SOPform(list(syms), minterms, dontcares) if minterms else None
    seconds = time.perf_counter() - t0
    if expr is None or isinstance(expr, BooleanFalse):
        return (), seconds
    if isinstance(expr, BooleanTrue):
        return ((),), seconds

    def literal(e) -> int:
        return ~index[e.args[0]] if isinstance(e, Not) else index[e]

    disjuncts = expr.args if isinstance(expr, Or) else (expr,)
    terms = []
    for d in disjuncts:
        lits = d.args if isinstance(d, And) else (d,)
        terms.append(tuple(sorted((literal(x) for x in lits), key=lambda j: (j if j >= 0 else ~j, j < 0))))
    terms.sort(key=lambda t: (len(t), [(j if j >= 0 else ~j, j < 0) for j in t]))  # fewest literals, then by index
    return tuple(terms), seconds


def _worker(conn, n: int, minterms: list[int], dontcares: list[int]) -> None:  # pragma: no cover - subprocess
    import sympy.logic.boolalg  # noqa: F401  (import before saying ready, so it is not timed)

    conn.send("ready")
    conn.send(_minimise(n, minterms, dontcares))
    conn.close()


def _in_worker(n: int, minterms: list[int], dontcares: list[int], time_limit: float):
    """Run :func:`_minimise` in a spawned process; None if it is not done within ``time_limit``."""
    import multiprocessing as mp

    ctx = mp.get_context("spawn")
    parent, child = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_worker, args=(child, n, minterms, dontcares), daemon=True)
    proc.start()
    child.close()
    try:
        if not parent.poll(STARTUP_SECONDS):
            raise RuntimeError("the Quine-McCluskey worker process did not start")
        parent.recv()  # "ready"
        if not parent.poll(time_limit):
            return None
        return parent.recv()
    except EOFError as exc:
        raise RuntimeError(f"the Quine-McCluskey worker process died (exit code {proc.exitcode})") from exc
    finally:
        if proc.is_alive():
            proc.terminate()
        proc.join(5)
        parent.close()
