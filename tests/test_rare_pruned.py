"""The pruned (beam) belief against exact enumeration."""

import numpy as np
import pytest

from coachbot.mind.comprehension import ComprehensionFilter
from coachbot.mind.grid_policies import GridHypotheses
from coachbot.mind.pruned import BeamBelief
from coachbot.planning.grid import grid_mdp
from coachbot.planning.rollout import step as mdp_step


def table_emissions(table):
    return lambda hs, steps: table[list(steps)][:, hs]


def test_a_beam_as_wide_as_the_space_is_exact():
    rng = np.random.default_rng(0)
    n, length = 4, 6
    table = np.log(rng.dirichlet(np.ones(3), size=(length, 16))[..., 0])
    beam = BeamBelief(n, 16, table_emissions(table), start=15)
    exact = ComprehensionFilter(n)
    for t in range(length):
        beam.observe()
        exact.observe(table[t])
        scores = exact.static_log_likelihoods()
        for h, v in beam.support.items():
            assert v == pytest.approx(scores[h])
        assert beam.top()[0] == int(np.argmax(scores))
    post = beam.posterior()
    assert sum(post.values()) == pytest.approx(1.0)


def test_local_search_reaches_a_far_optimum_in_one_move():
    n = 8
    target = 0b10110010
    # additive evidence: each factor agreeing with the target adds 1
    hs = np.arange(1 << n)
    score = np.array([-bin(h ^ target).count("1") for h in hs], dtype=float)
    beam = BeamBelief(n, 2, lambda h, steps: np.stack([score[h] for _ in steps]), start=0)
    beam.observe()
    assert beam.top()[0] == target
    assert beam.scored < (1 << n)  # it did not look at everything


def test_beam_agrees_with_exact_on_simulated_grid_players():
    rng = np.random.default_rng(4)
    side, n = 8, 8
    cells = rng.choice(side * side - 1, n, replace=False)
    fe = np.zeros((n, side * side))
    terminal = np.zeros((side, side), bool)
    for i, c in enumerate(cells):
        if i % 2 == 0:
            terminal.flat[c] = True
        fe[i, c] = 50.0 if i % 2 == 0 else -30.0
    g = grid_mdp(np.ones((side, side), bool), terminal=terminal)
    hyps = GridHypotheses(g, fe, -1.0, beta=1.0, tol=1e-5)
    lp_all = hyps.log_policies(np.arange(1 << n))
    agree = total = 0
    for _player in range(6):
        truth = (1 << n) - 1 & ~(1 << int(rng.integers(n)))
        s = side * side - 1
        moves = []
        for _ in range(20):
            if g.mdp.terminal[s]:
                break
            p = np.exp(lp_all[truth, s])
            nxt, _, _ = mdp_step(g.mdp, s, int(rng.choice(5, p=p / p.sum())), rng)
            moves.append((s, nxt))
            s = nxt

        def emissions(hs, steps, moves=moves):
            lp = hyps.log_policies(hs)
            return np.stack([np.log(np.exp(lp[:, a, :]) @ hyps._next_prob[:, a, b]) for a, b in (moves[t] for t in steps)])

        beam = BeamBelief(n, 8, emissions, start=(1 << n) - 1)
        exact = ComprehensionFilter(n)
        for t in range(len(moves)):
            beam.observe()
            exact.observe(emissions(np.arange(1 << n), range(t, t + 1))[0])
            scores = exact.static_log_likelihoods()
            agree += scores[beam.top()[0]] >= scores.max() - 1e-9
            total += 1
    assert total > 20 and agree / total >= 0.9
