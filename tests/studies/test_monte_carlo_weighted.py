"""Importance sampling with the mixture proposal: against closed forms, and its honesty.

Linear limit states in standard normals have p = Phi(-beta) exactly (one
half-space) and 1 - (1 - p1)(1 - p2) (two orthogonal half-spaces), computed
here from scipy, not by the code under test. Degenerate weights or no
failure give reliable: false and no interval, never [0, 0].
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.stats import norm

from sepcasadi.studies.monte_carlo_mixture import Mixture
from sepcasadi.studies.monte_carlo_weighted import weighted_estimate


def _draw(mix: Mixture, n: int, k: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """z from the mixture by numpy directly (component, then a shifted normal)."""
    rng = np.random.default_rng(seed)
    comp = rng.choice(len(mix.shares), size=n, p=mix.shares)
    z = rng.standard_normal((n, k))
    for j, c in enumerate(mix.centres, start=1):
        z[comp == j] += c
    return z, comp


def test_mixture_log_weight_is_the_density_ratio():
    """log w = log phi(z) - log q(z), q written out from scipy's normal pdf."""
    c = np.array([[6.0, 0.0], [0.0, -7.0]])
    mix = Mixture(c, ("a", "b"), 0.2)
    z = np.array([[0.3, -0.4], [5.5, 0.2], [0.1, -6.8]])
    phi = norm.pdf(z).prod(axis=1)
    q = 0.2 * phi + 0.4 * norm.pdf(z - c[0]).prod(axis=1) + 0.4 * norm.pdf(z - c[1]).prod(
        axis=1)
    np.testing.assert_allclose(mix.log_weight(z), np.log(phi / q), rtol=1e-12)


def test_weights_do_not_underflow_far_out():
    """A centre at |c| = 80: densities underflow, log weights stay finite and bounded."""
    mix = Mixture(np.array([[80.0, 0.0]]), ("far",))
    lw = mix.log_weight(np.array([[80.0, 0.0], [0.0, 0.0]]))
    assert np.all(np.isfinite(lw))
    assert lw.max() <= -np.log(mix.defensive) + 1e-12


@pytest.mark.parametrize("beta", [3.0, 5.0])
def test_one_linear_mode_agrees_with_phi_minus_beta(beta):
    """g = beta - alpha . z, 2,000 samples: the interval covers Phi(-beta), reliable."""
    alpha = np.array([0.6, -0.8, 0.0])
    mix = Mixture(beta * alpha[None, :], ("lin",))
    z, _ = _draw(mix, 2000, 3, seed=11)
    fails = z @ alpha >= beta
    est = weighted_estimate(fails, mix.log_weight(z), np.where(fails, "lin", ""))
    exact = norm.cdf(-beta)
    assert est.reliable, est.reason
    lo, hi = est.ci95
    assert lo < exact < hi
    assert est.se < 0.1 * exact  # the proposal works: 10 % or better
    assert est.ess_failures > 30 and est.mode_shares == {"lin": 1.0}


def test_two_orthogonal_modes_share_the_failures():
    """Two half-spaces at beta 3.5 and 4: p = 1 - (1-p1)(1-p2); each mode's share p_k / p."""
    b1, b2 = 3.5, 4.0
    mix = Mixture(np.array([[b1, 0.0], [0.0, b2]]), ("one", "two"))
    z, _ = _draw(mix, 4000, 2, seed=5)
    f1, f2 = z[:, 0] >= b1, z[:, 1] >= b2
    fails = f1 | f2
    labels = np.where(f1, "one", np.where(f2, "two", ""))
    est = weighted_estimate(fails, mix.log_weight(z), labels)
    p1, p2 = norm.cdf(-b1), norm.cdf(-b2)
    exact = 1 - (1 - p1) * (1 - p2)
    assert est.reliable
    assert est.ci95[0] < exact < est.ci95[1]
    assert abs(est.mode_shares["one"] - p1 / exact) < 0.1


def test_no_failure_is_unreliable_without_an_interval():
    est = weighted_estimate(np.zeros(100, dtype=bool), np.zeros(100))
    assert not est.reliable and est.ci95 is None and "no proposal sample fails" in est.reason


def test_degenerate_weights_are_unreliable_never_zero_width():
    """Every sample failing with one equal weight: zero spread, so no interval; a
    non-finite weight: unreliable; a single failure: an interval, marked unreliable."""
    same = weighted_estimate(np.ones(50, dtype=bool), np.full(50, -3.0))
    assert not same.reliable and same.ci95 is None and same.p == pytest.approx(np.exp(-3.0))
    tiny = weighted_estimate(np.ones(50, dtype=bool), np.full(50, -3870.0))  # p underflows
    assert not tiny.reliable and tiny.ci95 is None
    assert tiny.log10_p == pytest.approx(-3870.0 / np.log(10.0))
    bad = weighted_estimate(np.ones(5, dtype=bool), np.array([0, 0, np.nan, 0, 0.0]))
    assert not bad.reliable and bad.ci95 is None
    one = np.zeros(200, dtype=bool)
    one[3] = True
    single = weighted_estimate(one, np.full(200, -30.0))
    assert not single.reliable and single.p > 0
    assert single.ci95 is not None and single.ci95[1] > single.ci95[0]
    assert single.ess_failures == pytest.approx(1.0)
