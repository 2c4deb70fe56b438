"""The collaborative colour Sudoku of thesis 3.1.4: rules, solver, boards, game, simulated player, RARE coach."""
