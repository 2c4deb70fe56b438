"""RARE's belief machinery: pomegranate's forward pass against brute-force enumeration, the
comprehension filter's two backends, the observation functions, and the no-evidence cases."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from coachbot.mind import hmm
from coachbot.mind.comprehension import (
    BACKENDS, ComprehensionFilter, apply_factored, dense_transition, learning_matrices, sticky_matrices,
)
from coachbot.mind.factors import Factor, HypothesisSpace
from coachbot.mind.intervention import decide
from coachbot.mind.observation import bayes_posterior, observe, thesis_softmax
from coachbot.mind.grid_policies import GridHypotheses
from coachbot.planning.grid import grid_mdp

TOL = 1e-4  # pomegranate computes in float32


def random_case(rng, length, k):
    return np.log(rng.dirichlet(np.ones(4), size=(length, k))[..., 0])


@pytest.mark.parametrize("seed,length,k", [(0, 1, 2), (1, 3, 2), (2, 4, 4), (3, 3, 8)])
def test_family_likelihoods_equal_brute_force(seed, length, k):
    rng = np.random.default_rng(seed)
    e = random_case(rng, length, k)
    got = hmm.family_log_likelihoods(e)
    for h in range(k):  # each static hypothesis alone: a one-state HMM, enumerated
        want = hmm.brute_force_log_likelihood(e[:, [h]], np.array([1.0]))
        assert abs(got[h] - want) < TOL


@pytest.mark.parametrize("seed", range(4))
def test_sticky_forward_equals_brute_force(seed):
    rng = np.random.default_rng(seed)
    e = random_case(rng, 4, 4)
    prior = rng.dirichlet(np.ones(4))
    a = dense_transition(2, sticky_matrices(2, 0.1))
    f = hmm.forward(e, prior, a)
    assert abs(float(hmm.log_sum_exp(f[-1])) - hmm.brute_force_log_likelihood(e, prior, a)) < TOL


def test_literal_world_state_rare_hmm_equals_brute_force():
    """Thesis 3.1.3's RARE-HMM: hidden world states of a 1x3 grid, A from the MDP and pi, noisy B."""
    g = grid_mdp(np.ones((1, 3), bool), terminal=np.array([[True, False, False]]))
    hyp = GridHypotheses(g, np.array([[10.0, 0.0, 0.0]]), -1.0, beta=1.0)
    pi = np.exp(hyp.log_policies(np.array([1]))[0])  # [S, A]
    t = hyp._next_prob  # [A, S, S]
    a = np.einsum("sa,ast->st", pi, t)
    b = np.full((3, 3), 0.1) + np.eye(3) * 0.7  # observe the right cell with 0.8
    observations = [2, 1, 1, 0]
    log_b = np.log(b[:, observations].T)  # [length, N]
    tau = np.array([0.0, 0.0, 1.0])
    got = hmm.world_state_log_likelihood(a, log_b, tau)
    assert abs(got - hmm.brute_force_log_likelihood(log_b, tau, a)) < TOL


def test_comprehension_state_reduces_the_literal_hmm_when_the_world_is_observed():
    """With the world state observed exactly, log P(T | lambda_h) = sum log pi_h(a_t | s_t) + dynamics."""
    g = grid_mdp(np.ones((1, 4), bool), terminal=np.array([[True, False, False, True]]))
    hyp = GridHypotheses(g, np.array([[10.0, 0, 0, 0], [0, 0, 0, 100.0]]), -1.0, beta=1.0)
    path = [2, 1, 0]
    all_h = np.arange(4)
    e = np.stack([hyp.move_log_likelihood(all_h, s, s2) for s, s2 in zip(path, path[1:])])
    small = hmm.family_log_likelihoods(e)
    for h in all_h:
        pi = np.exp(hyp.log_policies(np.array([h]))[0])
        a = np.einsum("sa,ast->st", pi, hyp._next_prob)
        log_b = np.log(np.where(np.eye(4)[:, path].T > 0, 1.0, 1e-300))
        literal = hmm.world_state_log_likelihood(a, log_b, np.eye(4)[path[0]])
        assert abs(small[h] - literal) < TOL


def test_factored_transitions_match_dense():
    rng = np.random.default_rng(5)
    b = rng.dirichlet(np.ones(8))
    m = {**sticky_matrices(3, 0.05)}
    assert_allclose(apply_factored(b, 3, m), b @ dense_transition(3, m), atol=1e-12)
    m = learning_matrices(1, 0.7)
    assert_allclose(apply_factored(b, 3, m), b @ dense_transition(3, m), atol=1e-12)
    assert_allclose(dense_transition(3, m).sum(axis=1), 1.0)


@pytest.mark.parametrize("sticky", [0.0, 0.05])
def test_backends_agree_with_explanations(sticky):
    rng = np.random.default_rng(11)
    e = random_case(rng, 6, 8)
    filters = [ComprehensionFilter(3, sticky=sticky, backend=b) for b in BACKENDS]
    for t in range(6):
        for f in filters:
            f.observe(e[t])
        if t == 2:
            for f in filters:
                f.explain(0, 0.8)
    a, b = filters
    assert_allclose(a.posterior(), b.posterior(), atol=TOL)
    assert abs(a.log_likelihood - b.log_likelihood) < 6 * TOL


def test_sticky_filter_equals_brute_force():
    rng = np.random.default_rng(3)
    e = random_case(rng, 4, 4)
    f = ComprehensionFilter(2, sticky=0.1)
    for row in e:
        f.observe(row)
    a = dense_transition(2, sticky_matrices(2, 0.1))
    assert abs(f.log_likelihood - hmm.brute_force_log_likelihood(e, np.full(4, 0.25), a)) < 1e-9


def test_learning_after_an_explanation_moves_belief_to_knowing():
    f = ComprehensionFilter(1)
    f.observe(np.log(np.array([0.9, 0.1])))  # looks like it lacks the factor
    before = f.posterior()[1]
    f.explain(0, 0.8)
    assert f.posterior()[1] == pytest.approx(before + 0.8 * (1 - before))


def test_thesis_softmax_is_nearly_flat_and_bayes_is_not():
    rng = np.random.default_rng(0)
    ll = np.log(rng.dirichlet(np.ones(6), size=(10, 4))[..., 0]).sum(axis=0)
    thesis, bayes = thesis_softmax(ll), bayes_posterior(ll)
    assert thesis.max() - thesis.min() < 1e-3
    assert bayes.max() > 0.9
    assert np.argmax(thesis) == np.argmax(bayes)  # same ranking, very different confidence
    assert_allclose(observe(ll, "thesis"), thesis)
    with pytest.raises(ValueError):
        observe(ll, "maximum")


def test_zero_factors_and_empty_trajectories_give_a_uniform_posterior_and_no_interruption():
    assert ComprehensionFilter(0).posterior().tolist() == [1.0]
    assert_allclose(ComprehensionFilter(3).posterior(), np.full(8, 1 / 8))
    assert_allclose(ComprehensionFilter(3, backend="pomegranate").posterior("thesis"), np.full(8, 1 / 8))
    d = decide(np.array([1.0]), [], lambda hs: np.zeros(len(hs)), lambda hs: np.full(len(hs), -100.0), 5.0)
    assert not d.speak and d.reason == "nothing_to_correct"
    assert hmm.family_log_likelihoods(np.zeros((0, 4))).tolist() == [0.0] * 4


def test_hypothesis_space_labels_and_marginals():
    space = HypothesisSpace((Factor("row", "", ""), Factor("adj", "", ""), Factor("col", "", "", imagined=True)))
    assert space.size == 8 and space.truth == 0b011
    assert space.label(0b101) == "knows row; lacks adj; imagines col"
    assert space.missing(0b100) == ("row", "adj")
    p = np.zeros(8)
    p[0b011] = 1.0
    assert space.marginals(p).tolist() == [1.0, 1.0, 0.0]
    with pytest.raises(ValueError):
        HypothesisSpace((Factor("a", "", ""), Factor("a", "", "")))


def test_an_impossible_move_is_skipped_not_nan():
    import numpy as np

    from coachbot.mind.comprehension import ComprehensionFilter

    for backend in ("numpy", "pomegranate"):
        f = ComprehensionFilter(2, backend=backend)
        f.observe(np.log(np.array([0.5, 0.2, 0.2, 0.1])))
        before = f.posterior().copy()
        f.observe(np.full(4, -np.inf))  # no hypothesis could make this move
        assert f.skipped == 1 and f.moves == 1
        assert np.all(np.isfinite(f.posterior()))
        np.testing.assert_allclose(f.posterior(), before)
