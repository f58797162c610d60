"""Monte Carlo: importance sampling against plain sampling and a closed form; the hazard
metric per sample against an accurate run; scaled groups; samples.csv and the partial mark."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest
from scipy.special import ndtri

from sepcasadi.problem.loader import load_problem, parse_yaml, read_with_base, validate
from sepcasadi.report.monte_carlo import console_monte_carlo, write_monte_carlo
from sepcasadi.runtime.hazard import hazard_metric
from sepcasadi.runtime.simulate import simulate
from sepcasadi.studies.monte_carlo import MonteCarloOptions, run_monte_carlo
from sepcasadi.studies.monte_carlo_eval import sample_evaluator
from tests.conftest import PROBLEMS
from tests.helpers import interrupt_chunk

GAP = PROBLEMS / "verification" / "mc_gap.yaml"
PAPER = PROBLEMS / "paper_4deg.yaml"


def _gap(requirement: float):
    """mc_gap with another requirement: p = P(0.2 U < r) = 5 r exactly (U uniform)."""
    data = read_with_base(GAP)
    data["dispersions"]["requirement_m"] = requirement
    return validate(data, GAP)


def _opts(**kw) -> MonteCarloOptions:
    return MonteCarloOptions(**{"backend": "vm", "check": 0, "importance": 0, **kw})


def test_importance_sampling_agrees_with_plain_sampling_where_both_measure():
    """p = 0.1 exactly: plain and importance-sampling intervals both cover it."""
    res = run_monte_carlo(_gap(0.02), _opts(n=400, importance=300))
    imp = res.importance.estimate
    assert res.stats.p_collision_ci95[0] < 0.1 < res.stats.p_collision_ci95[1]
    assert imp.reliable and imp.ci95[0] < 0.1 < imp.ci95[1]
    lo, hi = res.stats.p_collision_ci95
    assert imp.ci95[0] < hi and lo < imp.ci95[1]
    # FORM: the limit state 0.2 Phi(u) = 0.02 is u = Phi^-1(0.1), in closed form
    mode = res.importance.form.modes[0]
    assert mode.mode.name == "core:booster" and mode.verified
    assert mode.u[0] == pytest.approx(float(ndtri(0.1)), abs=1e-3)
    assert mode.beta == pytest.approx(-float(ndtri(0.1)), abs=1e-3)
    assert 0.3 * imp.n < imp.failures < 0.7 * imp.n  # the proposal straddles the limit state
    assert res.estimate.method == "plain"  # 40 plain failures: enough


def test_importance_sampling_measures_what_plain_sampling_cannot(tmp_path):
    """p = 0.0025: 200 plain samples see about none; 200 weighted ones measure it; the
    report writes the p_failure block and the failure-mode and design-point figures."""
    res = run_monte_carlo(_gap(0.0005), _opts(n=200, importance=200))
    summary = write_monte_carlo(res, tmp_path)
    assert {"failure_modes.png", "design_point.png"} <= set(summary["files"])
    assert all((tmp_path / f).is_file() for f in summary["files"])
    assert summary["p_failure"]["method"] == "importance"
    assert summary["importance_sampling"]["form"][0]["verified"]
    imp = res.importance.estimate
    assert imp.ci95[0] < 0.0025 < imp.ci95[1]
    assert imp.ci95[1] - imp.ci95[0] < 0.002  # resolves it
    assert res.stats.p_collision_ci95[1] - res.stats.p_collision_ci95[0] > 0.01  # plain cannot
    est = res.estimate
    assert est.method == "importance" and est.ci95 == imp.ci95
    assert est.effective_failures == imp.ess_failures > 30


def test_unreachable_mode_gives_no_design_point_and_no_zero_interval():
    """Requirement -1 m: no dispersion reaches it; FORM says unreachable with the closest
    g (0.9 m at the 0.1 m bound of the uniform station: c = z - 1 + 1), IS is the nominal
    density alone, sees no failure, and reports no interval rather than [0, 0]."""
    res = run_monte_carlo(_gap(-1.0), MonteCarloOptions(n=20, backend="vm", check=0))
    assert res.stats.collisions == 0 and res.importance is not None
    mode = res.importance.form.modes[0]
    assert mode.unreachable and mode.beta is None
    assert mode.g_closest_m == pytest.approx(1.0, abs=1e-3)  # gap 0 at the low end, +1
    est = res.importance.estimate
    assert not est.reliable and est.ci95 is None
    assert res.estimate.method == "importance" and res.estimate.ci95 is None


def test_shifted_draws_are_weighted_to_the_nominal_density():
    """E_q[w] = 1 for the likelihood ratio w of the shifted proposal."""
    ev_plan = sample_evaluator(load_problem(GAP), backend="vm").plan
    _, log_w = ev_plan.shifted_samples(3, 0, 4000, np.array([0.5]))
    assert abs(np.exp(log_w).mean() - 1.0) < 0.04  # sd of the mean: 0.0085


def test_a_scaled_group_moves_its_parameters_by_one_draw():
    data = read_with_base(GAP)
    data["dispersions"]["entries"] = [parse_yaml(
        '{parameters: ["strapons.booster.cg_L[2]", "strapons.booster.cg_L[0]"],'
        ' scales: [1.0, -2.0], distribution: uniform, low: -0.1, high: 0.1}')]
    problem = validate(data, GAP)
    plan = sample_evaluator(problem, backend="vm").plan
    v = plan.samples(0, 0, 50)
    nominal = plan.nominal
    np.testing.assert_allclose(v[:, 1] - nominal[1], -2.0 * (v[:, 0] - nominal[0]), atol=1e-15)


@pytest.fixture(scope="module")
def paper_run():
    return run_monte_carlo(load_problem(PAPER), _opts(n=3, chunk=3, check=3))


def test_hazard_metric_per_sample_matches_an_accurate_run(paper_run):
    """Each batch sample within 1 mm of simulate + hazard_metric at the problem's tolerances."""
    problem = load_problem(PAPER)
    ev = sample_evaluator(problem, backend="vm")
    for r in range(len(paper_run.index)):
        p = ev.model.params.nominal()
        p[list(ev.plan.indices)] = paper_run.values[r]
        h = hazard_metric(simulate(ev.model, p, problem.simulation))
        for j, b in enumerate(h.bodies):
            assert abs(paper_run.clearance_by_strapon[r, j] - b.min_clearance_m) < 1e-3
            assert paper_run.collision_by_strapon[r, j] == b.collision
    assert paper_run.accuracy.max_clearance_diff_m < 1e-3


def test_samples_csv_and_the_partial_mark(paper_run, tmp_path, monkeypatch):
    summary = write_monte_carlo(paper_run, tmp_path)
    rows = list(csv.DictReader((tmp_path / "samples.csv").open(encoding="utf-8")))
    assert len(rows) == 3
    for s in paper_run.strapons:
        for key in ("min_clearance_m [m]", "t_min_clearance_s [s]", "parts [-]",
                    "t_first_contact_s [s]", "collision [-]", "failure_class [-]"):
            assert f"{s}.{key}" in rows[0]
    assert (float(rows[0]["windward.min_clearance_m [m]"])
            == paper_run.clearance_by_strapon[0, 1])
    json.dumps(summary)  # serialisable
    assert summary["partial"] is False and summary["accuracy_check"]["samples"] == 3

    interrupt_chunk(monkeypatch, 2)
    part = run_monte_carlo(load_problem(GAP), _opts(n=30, chunk=10, check=5))
    out = tmp_path / "partial"
    out.mkdir()
    s2 = write_monte_carlo(part, out)
    assert s2["partial"] is True and s2["n"] == 10 and s2["accuracy_check"] is None
    assert "PARTIAL" in console_monte_carlo(part)[0]


@pytest.mark.slow
@pytest.mark.parametrize("backend", ["rk4", "compiled"])
def test_batch_paths_against_the_accurate_run_on_the_paper(backend):
    """40 paper samples re-run accurately (problem tolerances, 1 ms output grid).

    rk4 keeps every clearance within 1 mm. The compiled CVODES batch refines
    on the problem's 5 ms grid and so shares its miss on sample 31 (a second
    local minimum 3.4 mm lower, deep inside the core: a collision either way,
    same flags), hence 5 mm for it.
    """
    from sepcasadi.runtime.compiler import find_compiler

    if find_compiler() is None:
        pytest.skip("no C compiler")
    res = run_monte_carlo(load_problem(PAPER), MonteCarloOptions(
        n=40, backend=backend, check=40, importance=0))
    assert res.backend == backend
    a = res.accuracy
    assert a.n == 40 and a.collision_flag_mismatches == 0
    if backend == "rk4":
        assert a.within_tolerance and a.max_clearance_diff_m < 1e-3
    else:
        assert a.max_clearance_diff_m < 5e-3


def test_fast_calls_follow_each_new_parameter_vector():
    """The refinement's calls cache the parameter vector: a new array is a new vector.

    (An ``id`` key handed back a freed array's vector to the next one at the
    same address, on the Dask workers: 22 mm off. Arrays dropped after each
    call, as a trajectory's are.)
    """
    import casadi as ca

    from sepcasadi.studies.monte_carlo_batch import _Call

    t, x, p = ca.SX.sym("t"), ca.SX.sym("x", 2), ca.SX.sym("p", 3)
    call = _Call(ca.Function("f", [t, x, p], [p[0] * x + t]))
    x0 = np.array([1.0, 2.0])
    for k in range(30):
        got = call(0.5, x0, np.array([float(k), 0.0, 0.0]))
        np.testing.assert_array_equal(got.ravel(), k * x0 + 0.5)


@pytest.mark.slow
def test_paper_samples_on_dask_are_the_local_ones():
    """Paper samples (not the gap case, whose metric is constant) on 2 Dask workers."""
    pytest.importorskip("distributed")
    problem = load_problem(PAPER)
    local = run_monte_carlo(problem, _opts(n=8, chunk=3))
    on_dask = run_monte_carlo(problem, _opts(n=8, chunk=3, workers=2))
    np.testing.assert_array_equal(on_dask.clearance_by_strapon, local.clearance_by_strapon)
    np.testing.assert_array_equal(on_dask.t_contact_by_strapon, local.t_contact_by_strapon)


@pytest.mark.slow
def test_subset_simulation_measures_what_plain_sampling_cannot():
    """p = 0.0025 exactly (5 r): subset simulation's interval covers it; it is the estimate."""
    res = run_monte_carlo(_gap(0.0005), _opts(n=100, importance=300, method="subset"))
    est = res.estimate
    assert est.method == "subset" and res.subset.reached
    assert est.ci95[0] < 0.0025 < est.ci95[1]
    assert res.importance is None
