"""SPEAR's pure core: predicates, SPEAR-IP (Eq. 3.1-3.4), greedy, update styles, text and QM."""

import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from coachbot.dialogue.templates import load_templates, spear_templates
from coachbot.errors import SolverFailed
from coachbot.explain.describe import (exact_update, raw_update, relaxed_update, render_dnf, score_update,
                                       update_text)
from coachbot.explain.predicates import (Predicate, PredicateSet, building_predicates, combine,
                                         evaluate_predicates, sphere_predicates, with_composites)
from coachbot.explain.qm import qm_minimise
from coachbot.explain.spear_ip import greedy_cover, solve_spear_ip
from coachbot.sim.evacuation.building import default_building_path, load_building
from coachbot.sim.evacuation.world import EvacuationWorld

ROOT = Path(__file__).resolve().parent.parent
L = 1e4
SPEAR = spear_templates()  # the phrasebook explain takes
DOUBLED = re.compile(r"\b(\w+)\s+\1\b", re.IGNORECASE)


def line_instance(extra_state: bool = False):
    """Six states in a line, four predicates. P0={0,1,2} c2, P1={2,3} c1, P2={3,4,5} c2, P3=all c5."""
    cols = [[0, 1, 2], [2, 3], [3, 4, 5], [0, 1, 2, 3, 4, 5]]
    n = 7 if extra_state else 6  # state 6: no predicate holds there
    m = np.zeros((n, 4), bool)
    for j, states in enumerate(cols):
        m[states, j] = True
    return sp.csc_matrix(m), np.array([2.0, 1.0, 2.0, 5.0])


def random_instance(seed: int, n_states: int = 80, n_preds: int = 60):
    rng = np.random.default_rng(seed)
    m = rng.random((n_states, n_preds)) < 0.08
    m[np.arange(n_states), rng.integers(0, n_preds, n_states)] = True  # every state coverable
    costs = rng.integers(1, 20, n_preds).astype(float)
    states = rng.permutation(n_states)
    return sp.csc_matrix(m), costs, np.sort(states[:30]), np.sort(states[30:40])


def is_cover(matrix, selected, targets) -> bool:
    m = sp.csr_matrix(matrix)
    return all(any(m[t, j] for j in selected) for t in targets)


def tutorial():
    b = load_building(default_building_path())
    return b, EvacuationWorld(b).grid


# ----------------------------------------------------------------------------- SPEAR-IP


@pytest.mark.parametrize("solver", ["highs", "cbc"])
def test_line_cover_case_1_optimum(solver):
    m, c = line_instance()
    r = solve_spear_ip(m, range(6), [], c, solver=solver)
    assert (r.selected, r.objective, r.cost, r.overlap, r.case, r.approximate) == ((0, 2), 4.0, 4.0, 0, 1, False)
    assert r.solver == solver and r.status == "optimal"
    r = solve_spear_ip(m, [0, 1, 2, 3], [4], c, solver=solver)  # P0+P1 keeps off state 4
    assert (r.selected, r.objective, r.case) == ((0, 1), 3.0, 1)


@pytest.mark.parametrize("solver", ["highs", "cbc"])
def test_line_cover_case_3_must_overlap(solver):
    m, c = line_instance()
    r = solve_spear_ip(m, range(6), [4], c, L=L, solver=solver)  # only P2 or P3 cover 5; both hold at 4
    assert (r.selected, r.overlap, r.case) == ((0, 2), 1, 3)
    assert r.objective == pytest.approx(4.0 + L)


def test_case_2_found_before_solving():
    m, c = line_instance(extra_state=True)
    for r in (solve_spear_ip(m, [0, 6], [], c), greedy_cover(m, [0, 6], [], c)):
        assert (r.case, r.objective, r.selected, r.uncovered) == (2, None, (), (6,))


def test_empty_targets_give_empty_cover():
    m, c = line_instance()
    r = solve_spear_ip(m, [], [4], c)
    assert (r.selected, r.objective, r.case, r.approximate) == ((), 0.0, 1, False)


def test_unknown_solver_raises_solver_failed():
    m, c = line_instance()
    with pytest.raises(SolverFailed, match="unknown SPEAR-IP solver 'gurobi'"):
        solve_spear_ip(m, [0], [], c, solver="gurobi")


def test_bad_costs_rejected():
    m, _ = line_instance()
    with pytest.raises(ValueError, match="cost"):
        solve_spear_ip(m, [0], [], [1.0, 0.0, 1.0, 1.0])


def test_tiny_time_limit_gives_approximate_valid_cover():
    rng = np.random.default_rng(5)
    coords = np.argwhere(np.ones((60, 60), bool))
    ps = sphere_predicates(coords, 5_000, rng, radius_range=(1.0, 4.0), templates=SPEAR)
    targets = np.flatnonzero(rng.random(ps.n_states) < 0.2)
    avoid = np.setdiff1d(np.arange(0, ps.n_states, 37), targets)
    r = solve_spear_ip(ps, targets, avoid, ps.costs, time_limit=1e-6)
    assert r.approximate and r.case in (1, 3)
    assert is_cover(ps.matrix, r.selected, targets)
    assert "time limit" in r.status


class FakeEngine:
    """A solver that finds nothing (or raises), to drive solve_spear_ip's failure handling."""

    def __init__(self, error=None):
        self.error = error

    def available(self):
        return True

    def actualSolve(self, lp):
        if self.error is not None:
            raise self.error
        lp.assignStatus(0, 0)  # not solved, no solution
        return 0


def test_solver_that_returns_nothing_raises_solver_failed(monkeypatch):
    import pulp

    from coachbot.explain import spear_ip

    m, c = line_instance()
    monkeypatch.setattr(spear_ip, "_engine", lambda *a, **k: FakeEngine())
    with pytest.raises(SolverFailed, match="returned no cover.*pip install highspy"):
        solve_spear_ip(m, range(6), [], c, solver="highs")
    monkeypatch.setattr(spear_ip, "_engine", lambda *a, **k: FakeEngine(pulp.PulpSolverError("boom")))
    with pytest.raises(SolverFailed, match="CBC failed on SPEAR-IP: boom.*reinstall pulp"):
        solve_spear_ip(m, range(6), [], c, solver="cbc")


def test_time_out_without_incumbent_falls_back_to_greedy(monkeypatch):
    from coachbot.explain import spear_ip

    m, c = line_instance()
    monkeypatch.setattr(spear_ip, "_engine", lambda *a, **k: FakeEngine())
    monkeypatch.setattr(spear_ip, "_highs_timed_out", lambda prob: True)
    r = solve_spear_ip(m, range(6), [], c, solver="highs")
    assert r.approximate and r.solver == "greedy" and "no incumbent" in r.status
    assert is_cover(m, r.selected, range(6))


def test_missing_highs_is_reported_with_the_fix(monkeypatch):
    import pulp

    monkeypatch.setattr(pulp.HiGHS, "available", lambda self: False)
    m, c = line_instance()
    with pytest.raises(SolverFailed, match="HiGHS is not available to PuLP.*pip install highspy"):
        solve_spear_ip(m, range(6), [], c, solver="highs")
    assert solve_spear_ip(m, range(6), [], c, solver="auto").solver == "cbc"  # auto falls back to CBC


@pytest.mark.parametrize("seed", range(6))
def test_highs_and_cbc_agree_and_greedy_is_a_valid_cover(seed):
    m, c, targets, avoid = random_instance(seed)
    h = solve_spear_ip(m, targets, avoid, c, solver="highs")
    b = solve_spear_ip(m, targets, avoid, c, solver="cbc")
    g = greedy_cover(m, targets, avoid, c)
    assert h.objective == pytest.approx(b.objective)
    for r in (h, b, g):
        assert is_cover(m, r.selected, targets)
        assert r.objective == pytest.approx(c[list(r.selected)].sum() + L * r.overlap)
    assert g.approximate and g.solver == "greedy"
    assert g.objective >= h.objective - 1e-9


# ----------------------------------------------------------------------------- predicates


def test_evaluate_predicates_and_set_operations():
    ps = evaluate_predicates([(Predicate("a", "room a"), np.array([1, 1, 0, 0], bool)),
                              (Predicate("b", "room b", 2.5), np.array([0, 1, 1, 0], bool))])
    assert ps.matrix.shape == (4, 2) and ps.matrix.dtype == bool
    assert ps.predicates[0].cost == len("room a") and ps.predicates[1].cost == 2.5
    assert ps.union([0, 1]).tolist() == [0, 1, 2]
    assert ps.subset([1]).states_of(0).tolist() == [1, 2]
    assert ps.within([0, 1, 3]).tolist() == [0]
    with pytest.raises(ValueError, match="has 3 states"):
        evaluate_predicates([(Predicate("a", "x"), np.ones(4, bool)), (Predicate("b", "y"), np.ones(3, bool))])
    with pytest.raises(ValueError, match="cost"):
        Predicate("z", "zero", 0.0)


def test_composites_are_deduplicated_by_state_set():
    kitchen = Predicate("room:kitchen", "the kitchen", kind="room")
    north = Predicate("half:north", "the north half of the building", kind="half")
    near = Predicate("near_exit:back", "near the back door", kind="near_exit")
    stove = Predicate("area:stove", "the stove", kind="area")
    ps = evaluate_predicates([
        (kitchen, np.array([1, 1, 1, 1, 0, 0], bool)),
        (north, np.array([1, 1, 0, 0, 1, 0], bool)),
        (near, np.array([1, 1, 0, 0, 0, 1], bool)),   # kitchen & near == kitchen & north == {0, 1}
        (stove, np.array([0, 0, 0, 1, 0, 0], bool)),  # inside the kitchen: kitchen & stove == stove
    ])
    out = with_composites(ps, 3, templates=SPEAR)
    composites = out.predicates[len(ps):]
    sets = [tuple(out.states_of(j)) for j in range(len(out))]
    assert len(set(sets)) == len(sets)  # every state set once
    # kitchen & near (11 + 18) is cheaper than kitchen & north (11 + 30) for the same states {0, 1}
    assert [p.phrase for p in composites] == ["the part of the kitchen near the back door"]
    assert composites[0].parts == ("room:kitchen", "near_exit:back") and composites[0].kind == "composite"
    assert composites[0].cost == kitchen.cost + near.cost
    assert out.states_of(len(ps)).tolist() == [0, 1]
    capped = with_composites(ps, 3, max_predicates=len(ps), templates=SPEAR)
    assert len(capped) == len(ps)


def test_composite_phrases_read_well():
    b, g = tutorial()
    out = with_composites(building_predicates(b, g, templates=SPEAR), 2, templates=SPEAR)
    phrases = [p.phrase for p in out.predicates]
    assert "the east half of the hallway" in phrases
    assert "the part of the hallway near the back door" in phrases
    assert not [p for p in phrases if DOUBLED.search(p)]


def test_building_predicates_on_tutorial():
    b, g = tutorial()
    ps = building_predicates(b, g, templates=SPEAR)
    kitchen = b.region_by_id("kitchen")
    j = ps.index("room:kitchen")
    assert ps.predicates[j].phrase == "the kitchen" and ps.predicates[j].cost == len("the kitchen")
    assert sorted(g.cells_of(ps.states_of(j))) == sorted(kitchen.cells)
    north, south = ps.states_of(ps.index("half:north")), ps.states_of(ps.index("half:south"))
    assert not set(north) & set(south) and len(north) + len(south) == g.mdp.n_states
    assert all(g.cell_of(s)[0] < 5 for s in north)
    assert ps.predicates[ps.index("quadrant:north-west")].phrase == "the north-west quarter of the building"
    near_back = ps.states_of(ps.index("near_exit:back"))
    assert ps.predicates[ps.index("near_exit:back")].phrase == "the area near the back door"
    assert ps.predicates[ps.index("near_exit:back")].locative == "near the back door"
    assert (9, 8) in g.cells_of(near_back) and (8, 8) in g.cells_of(near_back)
    assert all(abs(r - 9) + abs(c - 8) <= 3 for r, c in g.cells_of(near_back))


def test_sphere_predicates_deterministic_per_seed():
    coords = np.argwhere(np.ones((12, 12), bool))
    a = sphere_predicates(coords, 20, np.random.default_rng(3), templates=SPEAR)
    b = sphere_predicates(coords, 20, np.random.default_rng(3), templates=SPEAR)
    c = sphere_predicates(coords, 20, np.random.default_rng(4), templates=SPEAR)
    assert (a.matrix != b.matrix).nnz == 0 and a.ids == b.ids
    assert (a.matrix != c.matrix).nnz > 0
    assert all(len(a.states_of(j)) > 0 for j in range(len(a)))
    assert a.predicates[16].id == "sphere:17" and a.predicates[16].phrase == "zone 17"
    both = combine(a, sphere_predicates(coords, 2, np.random.default_rng(0), first_number=21, templates=SPEAR))
    assert len(both) == 22


# ----------------------------------------------------------------------------- text


def small_set() -> PredicateSet:
    return evaluate_predicates([
        (Predicate("room:kitchen", "the kitchen", kind="room"), np.array([1, 1, 1, 1, 0, 0], bool)),
        (Predicate("and(room:kitchen,half:north)", "the north half of the kitchen", parts=("room:kitchen", "half:north"),
                   kind="composite"), np.array([1, 1, 0, 0, 0, 0], bool)),
        (Predicate("area:stove", "the stove", kind="area"), np.array([0, 0, 1, 0, 0, 0], bool)),
        (Predicate("hallway:north", "the north hallway", kind="hallway"), np.array([0, 0, 0, 0, 1, 0], bool)),
    ])


def test_render_dnf_lists_and_groups():
    ps = small_set()
    assert render_dnf(ps, [0], templates=SPEAR) == "the kitchen"
    assert render_dnf(ps, [0, 3], templates=SPEAR) == "the kitchen or the north hallway"
    assert render_dnf(ps, [0, 2, 3], templates=SPEAR) == "the kitchen, the stove or the north hallway"
    assert render_dnf(ps, [3, 0], connector="and", templates=SPEAR) == "the north hallway and the kitchen"
    assert render_dnf(ps, [(0, 3), (2,)], templates=SPEAR) == "the kitchen and the north hallway, or the stove"
    assert render_dnf(ps, [(0, ~2)], templates=SPEAR) == "the kitchen but not the stove"
    assert render_dnf(ps, [(~3,)], templates=SPEAR) == "everywhere except the north hallway"
    doubled = evaluate_predicates([(Predicate("x", "the the porch"), np.ones(2, bool))])
    assert render_dnf(doubled, [0], templates=SPEAR) == "the porch"


@settings(max_examples=40, deadline=None)
@given(st.lists(st.integers(0, 40), min_size=1, max_size=5, unique=True))
def test_render_dnf_never_doubles_words(picks):
    b, g = tutorial()
    ps = with_composites(building_predicates(b, g, templates=SPEAR), 2, templates=SPEAR)
    picks = [p % len(ps) for p in picks]
    for connector in (None, "and"):
        text = render_dnf(ps, picks, connector=connector, templates=SPEAR)
        assert not DOUBLED.search(text), text
        assert text.count(",") <= len(picks)


def test_update_styles_over_and_understatement():
    ps = small_set()
    targets, avoid = [0, 1, 2], [5]
    c3 = relaxed_update(ps, targets, avoid, templates=SPEAR)  # "the kitchen" (11) beats north half + stove (38)
    assert (c3.style, c3.predicates, c3.overstatement, c3.understatement) == ("C3", (0,), 1, 0)
    assert c3.dnf == "the kitchen" and c3.states == (0, 1, 2, 3)
    c2 = exact_update(ps, targets, avoid=avoid, templates=SPEAR)
    assert (c2.style, c2.predicates, c2.overstatement, c2.understatement) == ("C2", (1, 2), 0, 0)
    assert c2.dnf == "the north half of the kitchen or the stove"
    # state 3 may be claimed: the kitchen is exact enough
    c2_dc = exact_update(ps, targets, dont_care=[3], avoid=avoid, templates=SPEAR)
    assert (c2_dc.predicates, c2_dc.overstatement) == ((0,), 1)
    coords = np.array([[1, 1], [1, 2], [1, 3], [2, 1], [5, 5], [6, 6]])
    c1 = raw_update(targets, coords, templates=SPEAR)
    assert (c1.style, c1.states, c1.overstatement, c1.understatement, c1.dnf) == ("C1", (0, 1, 2), 0, 0, "(1, 1-3)")
    assert raw_update([0, 3, 4], coords, templates=SPEAR).dnf == "(1, 1), (2, 1), (5, 5)"
    assert score_update(c3.states, targets) == (1, 0)


def test_relaxed_update_understates_when_some_targets_are_uncoverable():
    ps = evaluate_predicates([(Predicate("room:a", "room a", kind="room"), np.array([1, 1, 0, 0], bool))])
    u = relaxed_update(ps, [0, 3], [], templates=SPEAR)
    assert (u.style, u.predicates, u.overstatement, u.understatement) == ("C3", (0,), 1, 1)
    none = relaxed_update(ps, [2, 3], [], templates=SPEAR)
    assert none.style == "C1" and none.no_cover
    assert exact_update(ps, [0], templates=SPEAR).no_cover  # room a also holds at state 1: no exact cover


def test_explain_takes_its_words_from_the_caller():
    """explain reads no files: any phrasebook works, and update_text returns what the speaker renders."""
    from dataclasses import dataclass

    from coachbot.explain.phrasing import Words

    @dataclass(frozen=True)
    class Line:
        text: str
        template: str

    class Speaker(Words):
        def render(self, key, rng, **fields):
            return Line(self.fixed(key, **fields), f"{key}.0")

    words = Speaker({"spear_or": "or else", "spear_and": "plus", "spear_negative": "Mind {dnf}: the the fire."})
    ps = evaluate_predicates([(Predicate("room:a", "room a", kind="room"), np.array([1, 1, 0, 0], bool)),
                              (Predicate("room:b", "room b", kind="room"), np.array([0, 0, 1, 0], bool))])
    assert render_dnf(ps, [0, 1], templates=words) == "room a or else room b"
    said = update_text(relaxed_update(ps, [0, 1, 2], [3], templates=words), words, np.random.default_rng(0))
    assert said == Line("Mind room a plus room b: the fire.", "spear_negative.0")


def test_update_text_baseline_and_natural():
    ps = small_set()
    templates = load_templates("common", "evacuation", "spear")
    rng = np.random.default_rng(0)
    upd = relaxed_update(ps, [0, 1, 2, 4], [5], templates=SPEAR)
    assert upd.dnf == "the kitchen or the north hallway"
    assert update_text(upd, templates, rng, baseline=True).text == "There's a bad reward in the kitchen or the north hallway."
    assert update_text(upd, templates, rng, baseline=True, negative=False).text.startswith("There's a good reward in")
    natural = {update_text(upd, templates, rng).text for _ in range(12)}
    assert "Keep out of the kitchen and the north hallway: there's fire there." in natural
    assert all("the kitchen and the north hallway" in t and not DOUBLED.search(t) for t in natural)
    assert update_text(upd, templates, rng, negative=False).text in {
        "Head for the kitchen or the north hallway.", "Make for the kitchen or the north hallway: that's the safe way."}
    raw = raw_update([0, 1], np.array([[3, 4], [3, 5]]), no_cover=True, templates=SPEAR)
    said = update_text(raw, templates, rng).text
    assert said.startswith("I can't describe where the danger is with the words I have") and "(3, 4-5)" in said
    assert update_text(raw, templates, rng, baseline=True).text == "There's a bad reward in these cells (row, column): (3, 4-5)."
    with pytest.raises(ValueError, match="coach stays quiet"):
        update_text(raw_update([], templates=SPEAR), templates, rng)


# ----------------------------------------------------------------------------- Quine-McCluskey


def qm_set(vectors, targets):
    bits = np.array(vectors, bool)
    names = ["room a", "the north half", "near the door"]
    return evaluate_predicates([(Predicate(f"p:{j}", names[j]), bits[:, j]) for j in range(bits.shape[1])]), targets


def test_qm_minimal_dnf_without_dont_cares():
    vectors = [[a, b, c] for a in (0, 1) for b in (0, 1) for c in (0, 1)]  # all 8 combinations realised
    targets = [i for i, (a, b, c) in enumerate(vectors) if (a and b) or c]
    ps, targets = qm_set(vectors, targets)
    r = qm_minimise(ps, targets, templates=SPEAR)
    assert r.finished and r.terms == ((2,), (0, 1)) and r.dontcares == 0
    assert r.text == "near the door, or room a and the north half"  # the comma sets off the group
    assert sorted(r.states) == targets


def test_qm_uses_unrealised_combinations_as_dont_cares():
    ps, targets = qm_set([[1, 1, 0], [0, 0, 1], [0, 0, 0], [1, 0, 0]], [0, 1])
    r = qm_minimise(ps, targets, templates=SPEAR)
    assert r.terms == ((1,), (2,)) and r.dontcares == 4 and r.states == (0, 1)
    strict = qm_minimise(ps, targets, dont_cares=False, templates=SPEAR)
    assert strict.terms == ((0, 1, ~2), (~0, ~1, 2)) and strict.dontcares == 0
    assert strict.states == (0, 1)


def test_qm_worker_finishes_and_respects_its_bound():
    ps, targets = qm_set([[1, 1, 0], [0, 0, 1], [0, 0, 0], [1, 0, 0]], [0, 1])
    assert qm_minimise(ps, targets, time_limit=60, templates=SPEAR).terms == ((1,), (2,))
    rng = np.random.default_rng(0)  # 12 predicates, ~4k don't-cares: sympy needs minutes, far over 0.5 s
    big = sphere_predicates(np.argwhere(np.ones((30, 30), bool)), 12, rng, radius_range=(3.0, 8.0), templates=SPEAR)
    slow = qm_minimise(big, np.flatnonzero(rng.random(900) < 0.3), time_limit=0.5, templates=SPEAR)
    assert not slow.finished and slow.terms == () and slow.seconds == 0.5


def test_explain_imports_no_solver_until_used():
    code = ("import sys; import coachbot.explain.predicates, coachbot.explain.describe, coachbot.explain.qm, "
            "coachbot.explain.spear_ip; print([m for m in ('pulp', 'sympy', 'highspy', 'textual', 'rich', 'mcap') "
            "if m in sys.modules])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=120,
                         env={**os.environ, "PYTHONPATH": str(ROOT)})
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"


def test_bench_quick_rows():
    from coachbot.bench.spear import run

    result = run(quick=True)
    methods = {r["method"] for r in result["rows"]}
    assert {"spear-ip-highs", "spear-ip-cbc", "greedy", "pulp-dense-build", "quine-mccluskey", "spear-ip"} <= methods
    assert {r["case"] for r in result["rows"] if r["method"] == "spear-ip-highs"} >= {3}
    assert all(isinstance(r["seconds"], float) for r in result["rows"])
    reward = [r for r in result["rows"] if r["method"] == "spear-update"]
    assert len({r["variant"] for r in reward}) == 4  # 25x25, deterministic and 85%, fires on the route and uniform
    assert {r["style"].split()[0] for r in reward} == {"coach", "baseline", "exact", "raw"}
    for r in reward:  # seeded, so these are fixed outcomes, not flaky statistics
        assert r["improved"] + r["worse"] <= r["episodes"] and r["trapped"] <= r["episodes"]
        if "deterministic" in r["variant"]:  # the guard: no update makes a deterministic episode worse
            assert r["worse"] == 0 and r["trapped"] == 0 and r["reward_after"] >= r["reward_before"], r
