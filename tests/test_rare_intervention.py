"""The RARE-POMDP decision and Algorithm 1's correction, on hand-solved cases and on the Sudoku."""

import numpy as np
import pytest

from coachbot.mind.intervention import best_correction, decide
from coachbot.paths import domains_dir
from coachbot.sim.sudoku.board import load_sudoku
from coachbot.sim.sudoku.coach import SudokuMind
from coachbot.sim.sudoku.rules import EMPTY, cell_index
from coachbot.sim.sudoku.solver import Solver


def values_lacking(bit, bad=-100.0):
    """A player lacking factor ``bit`` fails (bad); one knowing it succeeds (0)."""
    return lambda hs: np.where(np.asarray(hs) >> bit & 1, 0.0, bad)


def test_algorithm1_adds_the_factor_whose_rollout_is_worth_most():
    post = np.array([0.05, 0.8, 0.05, 0.1])  # most likely: knows factor 0, lacks factor 1
    c = best_correction(post, [0, 1], values_lacking(1))
    assert c.estimate == 1 and c.factor == 1
    assert c.value_estimate == -100.0 and c.value_corrected == 0.0


def test_when_the_estimate_knows_everything_the_most_likely_missing_factor_is_named():
    post = np.array([0.0, 0.2, 0.1, 0.7])
    assert best_correction(post, [0, 1], values_lacking(0)).factor == 1  # P(lacks 1)=0.2 > P(lacks 0)=0.1


def test_interrupt_when_the_expected_benefit_beats_the_cost():
    post = np.array([0.0, 0.9, 0.0, 0.1])
    d = decide(post, [0, 1], values_lacking(1), lambda hs: np.full(len(hs), -100.0), 5.0)
    assert (d.speak, d.reason) == (True, "would_fail")
    assert d.benefit == pytest.approx(100.0)  # the staged move is bad for everyone; a correction fixes it
    assert d.p_missing == pytest.approx(0.9)
    d = decide(post, [0, 1], values_lacking(1), lambda hs: np.full(len(hs), -100.0), 150.0)
    assert (d.speak, d.reason) == (False, "estimate_fine")  # even the estimate gains less than the cost


def test_benefit_below_cost_when_the_belief_is_unsure():
    # The estimate (40%) lacks factor 1 and would gain 100, but the rest of the belief knows it:
    # the expected benefit is 40, below a cost of 50.
    post = np.array([0.0, 0.4, 0.3, 0.3])
    d = decide(post, [0, 1], values_lacking(1), values_lacking(1), 50.0)
    assert (d.speak, d.reason) == (False, "benefit_below_cost")
    assert d.benefit == pytest.approx(40.0)


def test_no_benefit_when_going_on_is_fine():
    post = np.array([0.0, 1.0, 0.0, 0.0])
    d = decide(post, [0, 1], values_lacking(1), lambda hs: np.zeros(len(hs)), 5.0)
    assert not d.speak and d.reason == "estimate_fine"


def test_expected_benefit_weighs_the_belief():
    # Only the 30% of the belief lacking factor 1 would gain 100; the estimate itself gains too.
    post = np.array([0.0, 0.3, 0.0, 0.7])
    go_on = values_lacking(1)
    d = decide(post, [0, 1], lambda hs: np.zeros(len(hs)), go_on, 5.0)
    assert d.benefit == pytest.approx(30.0)


def sudoku_mind():
    dom = load_sudoku(domains_dir() / "sudoku" / "thesis.toml")
    return dom, SudokuMind(dom, Solver(), backend="numpy")


def test_sudoku_staging_decision_names_the_rule_and_the_breakage():
    dom, mind = sudoku_mind()
    board, index = dom.board, cell_index((5, 4))  # next to the pre-placed red at row 6, column 6
    mind.observe_stage(board, index, 0, frozenset())
    d = mind.decide(board, index, 0, frozenset())
    assert d.doomed and d.intervention.speak
    assert dom.factors[d.intervention.correction.factor].factor.id == "row"
    assert d.breakage.kind == "row" and d.breakage.other == (5, 5)


def test_sudoku_a_fine_staged_block_is_not_interrupted():
    dom, mind = sudoku_mind()
    board, index = dom.board, cell_index((5, 4))
    ok = next(c for c in range(6) if not mind.policies.doomed(board, index)[c])
    mind.observe_stage(board, index, ok, frozenset())
    d = mind.decide(board, index, ok, frozenset())
    assert not d.doomed and not d.intervention.speak and d.breakage is None


def test_sudoku_costs_come_from_the_domain_file():
    dom, _ = sudoku_mind()
    import dataclasses
    expensive = dataclasses.replace(dom, costs=dataclasses.replace(dom.costs, interrupt=1000.0))
    mind = SudokuMind(expensive, Solver(), backend="numpy")
    index = cell_index((5, 4))
    mind.observe_stage(dom.board, index, 0, frozenset())
    d = mind.decide(dom.board, index, 0, frozenset())
    assert d.doomed and not d.intervention.speak


def test_policies_respect_believed_rules():
    dom, mind = sudoku_mind()
    board = list((EMPTY,) * 36)
    board[cell_index((5, 5))] = 0
    board = tuple(board)
    lp = mind.policies.log_policies(board, cell_index((5, 4)), np.array([0b000, 0b001, 0b011]))
    # knowing nothing: uniform; knowing the row rule: red unlikely; red also touches: even less with adjacency
    assert np.allclose(np.exp(lp[0]), 1 / 6)
    assert lp[1, 0] < lp[0, 0] - 5
    assert lp[2, 0] < lp[1, 0] - 5
