"""FORM by NLP on limit states whose design point is known in closed form.

The u -> x map (truncated normals through erfinv) is checked against
scipy.stats.truncnorm; the FORM NLP on a linear limit state in two dispersed
entries against beta = c / |a sigma| (then Phi(-beta) is the exact
probability); an unreachable mode against the truncation bound.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
from scipy.stats import norm, truncnorm

from sepcasadi.problem.dispersions import Dispersion
from sepcasadi.solvers.form import build_form_nlp, solve_form
from sepcasadi.studies.dispersion import DispersionPlan
from sepcasadi.studies.monte_carlo_form import standard_normal_map


def _plan(sigmas: tuple[float, ...], truncate: float, nominal: tuple[float, ...],
          relative: bool = False) -> DispersionPlan:
    entries = tuple(Dispersion(parameters=(f"x{i}",), distribution="normal", sigma=s,
                               truncate_sigma=truncate, relative=relative)
                    for i, s in enumerate(sigmas))
    k = len(sigmas)
    return DispersionPlan(tuple(f"x{i}" for i in range(k)), tuple(range(k)),
                          np.array(nominal, dtype=float), entries, tuple(range(k)), np.ones(k))


def test_map_is_the_truncated_normal_quantile_of_phi_u():
    """x = mu + sigma truncnorm.ppf(Phi(u)) (scipy) for a 3-sigma truncation, relative."""
    plan = _plan((0.05, 0.2), 3.0, (10.0, 2.0), relative=True)
    fun = standard_normal_map(plan)
    for u in ([0.3, -1.7], [2.9, 4.5], [-5.0, 0.0]):
        x = np.array(fun(np.array(u))).ravel()
        want = [10.0 * (1 + truncnorm.ppf(norm.cdf(u[0]), -3, 3, scale=0.05)),
                2.0 * (1 + truncnorm.ppf(norm.cdf(u[1]), -3, 3, scale=0.2))]
        np.testing.assert_allclose(x, want, rtol=1e-10)


def _linear_g(plan: DispersionPlan, a: np.ndarray, c: float) -> ca.Function:
    """g(u) = c - a . x(u) through the dispersion map."""
    fun = standard_normal_map(plan)
    u = ca.MX.sym("u", fun.size1_in(0))
    return ca.Function("g", [u], [c - ca.dot(ca.DM(a), fun(u))])


def test_form_on_a_linear_limit_state_in_two_dispersed_entries():
    """x_i = sigma_i u_i (10-sigma truncation: the map is linear to rounding), g = c - a.x:
    beta = c / sqrt((a1 s1)^2 + (a2 s2)^2), u* = beta alpha, exactly."""
    s, a, c = np.array([0.3, 1.5]), np.array([2.0, -0.7]), 4.0
    plan = _plan(tuple(s), 10.0, (0.0, 0.0))
    sol = solve_form(build_form_nlp(_linear_g(plan, a, c)), [("origin", np.zeros(2)),
                                                             ("far", np.array([-3.0, 3.0]))])
    beta = c / np.hypot(a[0] * s[0], a[1] * s[1])
    assert sol.converged and not sol.unreachable
    assert abs(sol.beta - beta) < 1e-3
    alpha = a * s / np.hypot(*(a * s))
    np.testing.assert_allclose(sol.u, beta * alpha, atol=1e-3)
    assert abs(sol.p_form - norm.cdf(-beta)) < 1e-3 * norm.pdf(beta) * 2


def test_form_through_a_truncation_is_nonlinear_but_exact_in_u():
    """3-sigma truncation: g = c - x1 with x1 = sigma Phi_T^-1(Phi(u)); the limit state
    x1 = c is u* = Phi^-1((Phi_T(c / sigma)... )): computed here by scipy, not the map."""
    sigma, c = 0.5, 1.2  # 2.4 sigma, inside the truncation
    plan = _plan((sigma, 1.0), 3.0, (0.0, 0.0))
    sol = solve_form(build_form_nlp(_linear_g(plan, np.array([1.0, 0.0]), c)),
                     [("origin", np.zeros(2))])
    u_star = norm.ppf(truncnorm.cdf(c / sigma, -3, 3))
    assert sol.converged
    assert abs(sol.beta - u_star) < 1e-3
    assert abs(sol.u[1]) < 1e-4


def test_unreachable_mode_inside_the_truncation():
    """g = c - x1, c beyond the 3-sigma bound: no failure point; the closest g is c - 3 sigma."""
    sigma, c = 0.5, 1.8
    plan = _plan((sigma,), 3.0, (0.0,))
    sol = solve_form(build_form_nlp(_linear_g(plan, np.array([1.0]), c)),
                     [("origin", np.zeros(1))])
    assert not sol.converged and sol.unreachable
    assert sol.beta is None and sol.p_form is None
    assert abs(sol.g_closest - (c - 3 * sigma)) < 1e-4
