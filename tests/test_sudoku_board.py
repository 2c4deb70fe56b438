"""Colour Sudoku: the solver against brute force, the generator, failure explanations, the loader."""

import itertools

import numpy as np
import pytest

from coachbot.errors import DomainError
from coachbot.paths import domains_dir
from coachbot.sim.sudoku.board import human_order, load_sudoku, parse_sudoku, robot_order
from coachbot.sim.sudoku.explain import explain_failure
from coachbot.sim.sudoku.generate import board_rows, generate_board, random_solution
from coachbot.sim.sudoku.rules import (
    ADJ, COL, EMPTY, ROW, TRUE_RULES, allowed, cell_index, consistent, first_violation,
)
from coachbot.sim.sudoku.solver import Solver, solve

THESIS = domains_dir() / "sudoku" / "thesis.toml"


def brute_force_completable(board, flags):
    empties = [i for i, v in enumerate(board) if v == EMPTY]
    for colours in itertools.product(range(6), repeat=len(empties)):
        b = list(board)
        for i, c in zip(empties, colours):
            b[i] = c
        if consistent(tuple(b), flags):
            return True
    return False


def test_empty_board_solution_obeys_both_rules():
    sol = solve((EMPTY,) * 36, TRUE_RULES)
    assert EMPTY not in sol and consistent(sol, TRUE_RULES)
    for r in range(6):
        assert sorted(sol[r * 6:(r + 1) * 6]) == list(range(6))


@pytest.mark.parametrize("seed", range(24))
def test_solver_agrees_with_brute_force_on_nearly_full_boards(seed):
    rng = np.random.default_rng(seed)
    sol = random_solution(rng)
    board = list(sol)
    for i in rng.choice(36, 4, replace=False):
        board[i] = EMPTY
    if seed % 2:  # break it: change one placed block to a colour that still fits locally, or not
        j = int(rng.choice([i for i in range(36) if board[i] != EMPTY and i // 6 in (2, 3)]))
        board[j] = int(rng.integers(6))
    board = tuple(board)
    for flags in (TRUE_RULES, ROW, ADJ, ROW | COL):
        got = solve(board, flags)
        assert (got is not False) == brute_force_completable(board, flags)
        if got:
            assert consistent(got, flags)


def test_solver_cache_and_direct_breaks():
    s = Solver()
    board = (0,) + (EMPTY,) * 35
    assert s.completable_after(board, 1, 0, TRUE_RULES) is False  # red next to red
    assert s.completable(board, TRUE_RULES) is True
    assert s.completable(board, TRUE_RULES) is True and s.searches == 1
    assert s.completable(board, 0) is True  # no rules: always


def test_undecided_within_budget_is_none_not_a_guess():
    assert solve((EMPTY,) * 36, ROW | ADJ | COL | 8, budget=50) is None


@pytest.mark.parametrize("seed", range(20))
def test_generated_boards_always_load(seed):
    board = generate_board(np.random.default_rng(seed), clues=int(np.random.default_rng(seed).integers(0, 16)))
    rows = board_rows(board)
    text = THESIS.read_text()
    start = text.index("rows = [")
    end = text.index("]", start) + 1
    text = text[:start] + "rows = [\n" + "".join(f'  "{r}",\n' for r in rows) + "]" + text[end:]
    d = parse_sudoku(text, "gen.toml")
    assert d.board == board and Solver().completable(board, TRUE_RULES)


def test_explanations_name_the_constraint():
    board = [EMPTY] * 36
    board[cell_index((5, 5))] = 0  # red in the human's nearest row, last column
    board = tuple(board)
    assert explain_failure(board, cell_index((5, 1)), 0).kind == "row"
    b = explain_failure(board, cell_index((4, 4)), 0)
    assert b.kind == "adjacent" and b.other == (5, 5)
    assert b.rule == "neighbours_distinct"
    assert explain_failure(board, cell_index((5, 1)), 0).rule == "row_unique"


def test_legal_but_doomed_move_is_explained_by_propagation():
    rng = np.random.default_rng(7)
    for _ in range(200):
        board = list(generate_board(rng, clues=14))
        s = Solver()
        for i in range(36):
            if board[i] != EMPTY:
                continue
            for c in range(6):
                if allowed(tuple(board), i, TRUE_RULES) >> c & 1 and s.completable_after(tuple(board), i, c, TRUE_RULES) is False:
                    b = explain_failure(tuple(board), i, c)
                    assert b.kind in ("no_room", "stuck_cell", "deep")
                    assert b.rule == "completable"
                    return
    pytest.fail("no legal-but-doomed move found")


def test_fill_orders():
    d = load_sudoku(THESIS)
    h, r = human_order(d.board), robot_order(d.board)
    assert all(i // 6 in (3, 4, 5) for i in h) and all(i // 6 in (0, 1, 2) for i in r)
    assert [i // 6 for i in h] == sorted((i // 6 for i in h), reverse=True)  # nearest row first
    first_row = [i % 6 for i in h if i // 6 == 5]
    assert first_row == sorted(first_row, reverse=True)  # right to left
    assert set(h) | set(r) == {i for i, v in enumerate(d.board) if v == EMPTY}


def test_there_are_at_least_three_boards_and_all_load():
    files = sorted((domains_dir() / "sudoku").glob("*.toml"))
    assert len(files) >= 3
    for p in files:
        d = load_sudoku(p)
        assert first_violation(d.board, TRUE_RULES) is None


BASE = THESIS.read_text()


@pytest.mark.parametrize("edit,needle", [
    (('  "O..P.R",', '  "O..PPR",'), "row rule"),          # purple twice in a row (and touching)
    (('  "......",\n  "O..P.R",', '  "...P..",\n  "O..P.R",'), "adjacency rule"),
    (('  "O..P.R",', '  "O..P.",'), "has 5 cells"),
    (('  "O..P.R",', '  "O..P.X",'), "'X'"),
    (("robot_every = 2", "robot_every = 0"), "play.robot_every"),
    (('kind = "row_unique"', 'kind = "column_unique"'), "imagined = true"),
    (('kind = "row_unique"', 'kind = "row_uniq"'), "factor[0].kind"),
    (("interrupt = 5.0", "interrupt = -1.0"), "costs.interrupt"),
    (("[coach]\n", "[coach]\nvoice = 1\n"), "coach.voice"),
    (('observation = "bayes"', 'observation = "max"'), "belief.observation"),
])
def test_bad_board_files_raise_domain_errors(edit, needle):
    assert edit[0] in BASE
    with pytest.raises(DomainError) as err:
        parse_sudoku(BASE.replace(*edit), "bad.toml")
    assert "bad.toml" in str(err.value) and needle in str(err.value)


def test_an_unsolvable_board_is_refused_with_its_line():
    # Row 1 holds five colours; the sixth (red) cannot go in its last cell, which touches a red.
    text = BASE.replace('  "..P...",\n  "......",', '  "OYGBP.",\n  "....R.",')
    with pytest.raises(DomainError) as err:
        parse_sudoku(text, "bad.toml")
    assert "cannot be completed" in str(err.value)
    assert err.value.line == next(i for i, l in enumerate(text.splitlines(), 1) if l.startswith("rows"))


def test_a_rule_breaking_preplaced_pair_names_its_line():
    text = BASE.replace('  "O..P.R",', '  "O..PPR",')
    with pytest.raises(DomainError) as err:
        parse_sudoku(text, "bad.toml")
    assert err.value.line == next(i for i, l in enumerate(text.splitlines(), 1) if "O..PPR" in l)
