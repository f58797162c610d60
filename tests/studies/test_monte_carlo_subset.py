"""Subset simulation against closed forms: a linear limit state in standard normals has
p = Phi(-beta) exactly (scipy), and a parabolic one a known value by 1-D integration."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import integrate
from scipy.stats import norm

from sepcasadi.studies.monte_carlo_subset import subset_simulation


@pytest.mark.parametrize("beta", [2.5, 4.0])
def test_linear_limit_state_in_ten_dimensions(beta):
    alpha = np.ones(10) / np.sqrt(10.0)
    est = subset_simulation(lambda z: beta - z @ alpha, 10, n=2000, seed=3)
    exact = norm.cdf(-beta)
    assert est.reached and est.ci95 is not None
    assert est.ci95[0] < exact < est.ci95[1]
    assert 0.05 < est.cov < 0.6  # a real, finite spread


def test_parabolic_limit_state():
    """g = 3 - z1 - 0.2 z2^2: p = E[Phi(-(3 - 0.2 z2^2))] over z2, by quadrature."""
    exact = integrate.quad(lambda x: norm.cdf(-(3 - 0.2 * x * x)) * norm.pdf(x), -12, 12)[0]
    est = subset_simulation(lambda z: 3 - z[:, 0] - 0.2 * z[:, 1] ** 2, 2, n=2000, seed=8)
    assert est.ci95[0] < exact < est.ci95[1]


def test_unreached_failure_gives_no_interval():
    est = subset_simulation(lambda z: 50.0 + 0 * z[:, 0], 2, n=200, max_levels=3)
    assert not est.reached and est.ci95 is None
