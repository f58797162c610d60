"""Worst-case search by NLP: box, formulation, active-entry multistart, margin, study.

Fast tests use the paper model with small boxes, or toy CasADi Functions
through the same NLP builder; the whole paper study (all 1024 corners, the
margin) is ``slow``.
"""

from __future__ import annotations

import dataclasses
import json
import math

import casadi as ca
import numpy as np
import pytest

from sepcasadi import names
from sepcasadi.cli import main
from sepcasadi.errors import NumericalFailure, ProblemError
from sepcasadi.model.build import build_model
from sepcasadi.problem.loader import load_problem
from sepcasadi.report.worst_case import console_worst_case, summary_entries, write_worst_case
from sepcasadi.runtime.evaluator import make_evaluator
from sepcasadi.runtime.output_names import all_clearances, core_clearances
from sepcasadi.runtime.settings import IntegratorSettings
from sepcasadi.runtime.simulate import output_grid, simulate
from sepcasadi.solvers.box import UncertainBox, uncertainty_box
from sepcasadi.solvers.entries import entry_family
from sepcasadi.solvers.formulation import EntryFamily, build_worst_case_nlp
from sepcasadi.solvers.margin import (
    INTEGRATION_FAILED,
    UNVERIFIED,
    MarginStep,
    robustness_margin,
)
from sepcasadi.solvers.margin_search import MarginSearch
from sepcasadi.solvers.multistart import Start, multistart, screen_starts
from sepcasadi.studies.worst_case import WorstCaseOptions, build_search, run_worst_case
from tests.conftest import PROBLEMS
from tests.helpers import toy_family

SHORT = PROBLEMS / "verification" / "worst_case_short.yaml"
# The formulation tests need a run whose clearance grows through the window (its
# active entry at the window's first time, near-linear effects): the earlier
# two-column calibration has one. The paper file (paper's calibration with the
# estimated free-body data) collides inside the window.
TWO_COLUMN = PROBLEMS / "verification" / "two_column.yaml"


@pytest.fixture(scope="module")
def paper_model(paper_problem):
    return build_model(paper_problem)


@pytest.fixture(scope="module")
def two_column_problem():
    # the window metric (an option since the hazard metric became the default)
    return load_problem(TWO_COLUMN, ["analysis.window=[0.5, 0.85]"])


WINDOW = WorstCaseOptions(objective="window")


@pytest.fixture(scope="module")
def two_column_model(two_column_problem):
    return build_model(two_column_problem)


@pytest.fixture(scope="module")
def short_problem():
    return load_problem(SHORT)


def _toy_box(n: int = 2) -> UncertainBox:
    return UncertainBox(tuple(f"p{i}" for i in range(n)), np.zeros(n), np.ones(n),
                        np.full(n, 0.5), ("parameter",) * n)


# --- the box ----------------------------------------------------------------------------


def test_box_of_the_paper_problem(paper_problem, paper_model):
    box = uncertainty_box(paper_problem, paper_model)
    assert len(box) == 10 and box.n_corners() == 1024
    assert all(n.startswith("strapons.") and ".aero.multipliers." in n for n in box.names)
    np.testing.assert_allclose(box.lower, 0.75)
    np.testing.assert_allclose(box.upper, 1.25)
    corners = box.corners()
    assert corners.shape == (1024, 10) and len({tuple(c) for c in corners}) == 1024
    lhs = box.latin_hypercube(16, seed=3)
    assert box.contains(lhs.min(axis=0)) and box.contains(lhs.max(axis=0))
    # one point per stratum in every coordinate
    for j in range(10):
        strata = np.floor((lhs[:, j] - 0.75) / 0.5 * 16).astype(int)
        assert sorted(strata) == list(range(16))


def test_unknown_uncertain_parameter_is_one_line_problem_error(tmp_path, paper_model):
    bad = ["uncertainty.parameters=[{parameter: strapons.windward.mas, low: 1, high: 2}]"]
    problem = load_problem(PROBLEMS / "paper_4deg.yaml", bad)
    with pytest.raises(ProblemError) as err:
        uncertainty_box(problem, paper_model)
    msg = str(err.value)
    assert "\n" not in msg and "uncertainty.parameters.0.parameter" in msg
    assert "strapons.windward.mas" in msg and "strapons.windward.mass" in msg  # the hint
    out = tmp_path / "out"
    assert main(["worst-case", str(PROBLEMS / "paper_4deg.yaml"), "--out", str(out),
                 "--set", bad[0]]) == 2
    assert not out.exists()


def test_duplicate_and_empty_boxes_are_problem_errors(paper_model):
    dup = ["uncertainty.parameters=[{parameter: strapons.windward.aero.multipliers.C_SF, "
           "low: 0, high: 2}]"]
    with pytest.raises(ProblemError, match="uncertainty.parameters.0.parameter"):
        uncertainty_box(load_problem(PROBLEMS / "paper_4deg.yaml", dup), paper_model)
    with pytest.raises(ProblemError, match="box is empty"):
        uncertainty_box(load_problem(PROBLEMS / "paper_4deg.yaml", ["uncertainty.aero=false"]),
                        paper_model)


def test_widening_allows_sign_change_unless_told(paper_problem, paper_model):
    box = uncertainty_box(paper_problem, paper_model)
    np.testing.assert_allclose(box.widened(1.5).lower, -0.5)
    np.testing.assert_allclose(box.widened(1.5, allow_sign_change=False).lower, 0.0)
    np.testing.assert_allclose(box.widened(1.5).upper, 2.5)
    np.testing.assert_allclose(box.widened(0.5, allow_sign_change=False).lower, 0.5)


# --- the formulation, without IPOPT ------------------------------------------------------


def test_nlp_is_built_not_solved_and_evaluates_the_active_entry(two_column_problem,
                                                               two_column_model):
    setup = build_search(two_column_problem, WINDOW, model=two_column_model)
    nlp, family, box = setup.nlp, setup.family, setup.box
    np.testing.assert_array_equal(nlp.lbx, 0.0)
    np.testing.assert_array_equal(nlp.ubx, 1.0)
    np.testing.assert_allclose(nlp.x0, 0.5)  # nominal = centre of [0.75, 1.25]
    assert set(nlp.nlp) == {"x", "p", "f"} and nlp.nlp["x"].numel() == 10
    assert nlp.options["ipopt.hessian_approximation"] == "limited-memory"
    values = family.evaluate(box.nominal)
    e = int(np.argmin(values))
    assert family.labels[e] == "windward at t = 0.5 s"  # the window's first time
    # the same metric from the package's simulate() (1e-10 BDF vs the search's 1e-8 Adams)
    traj = simulate(two_column_model, two_column_model.params.nominal(),
                    two_column_problem.simulation)
    window = list(setup.metric.columns(traj.t))
    windward = names.clearance("windward")
    assert values[e] == pytest.approx(traj[windward][window].min(), abs=1e-5)
    assert setup.metric.evaluate(traj).output == windward
    f = ca.Function("f", [nlp.nlp["x"], nlp.nlp["p"]], [nlp.nlp["f"]])
    at_x0 = float(f(nlp.x0, nlp.parameters(box, family.q_table[e])))
    assert at_x0 == pytest.approx(values[e], abs=1e-6)  # point Function == grid Function
    assert len(family.labels) == 2 * len(window) and not family.constant.any()


def test_clearance_at_t0_is_a_constant_entry(paper_problem, paper_model):
    box = uncertainty_box(paper_problem, paper_model)
    ev = make_evaluator(paper_model, output_grid(paper_problem.simulation), box.names)
    family = entry_family(ev, all_clearances(paper_model), [0, 1, 100], screen_points=0)
    # rows: leeward, windward, leeward-windward; t = 0 does not depend on the multipliers
    assert family.constant.tolist() == [True] * 3 + [False] * 6
    np.testing.assert_allclose(family.evaluate(box.nominal)[:2], 0.10, atol=1e-12)


# --- toy problems through the same builder -----------------------------------------------


def test_toy_interior_worst_case_and_entry_switching():
    th = ca.MX.sym("th", 2)
    e1 = (th[0] - 0.3) ** 2 + (th[1] - 0.6) ** 2 + 0.2  # interior minimum 0.2 at (0.3, 0.6)
    e2 = 0.5 + 0.1 * th[0]  # monotone: minimum 0.5 at th0 = 0
    family = toy_family(ca.Function("E", [th], [ca.vertcat(e1, e2)]))
    box = _toy_box()
    nlp = build_worst_case_nlp(family.objective, box, family.q_table[0])
    # from (1, 1) entry 2 is active (0.6 < 0.85); its optimum (0, 1) makes entry 1 active
    result = multistart(nlp, family, box, [Start(np.array([1.0, 1.0]), "corner")])
    best = result.best
    assert best.success and best.rounds == 2 and best.entry == 0
    assert best.value == pytest.approx(0.2, abs=1e-7)
    np.testing.assert_allclose(best.theta, [0.3, 0.6], atol=1e-4)
    assert result.n_at_best == 1


def test_toy_worst_case_at_a_bound_with_multipliers():
    th = ca.MX.sym("th", 2)
    e = 1.0 - 0.5 * th[0] + 0.2 * th[1]  # worst at (1, 0)
    family = toy_family(ca.Function("E", [th], [e]))
    box = _toy_box()
    nlp = build_worst_case_nlp(family.objective, box, family.q_table[0])
    sol = nlp.solve()
    np.testing.assert_allclose(sol.theta, [1.0, 0.0], atol=1e-6)
    assert sol.lam_theta[0] < 0 < sol.lam_theta[1] or sol.lam_theta[0] > 0 > sol.lam_theta[1]
    np.testing.assert_allclose(np.abs(sol.lam_theta), [0.5, 0.2], rtol=1e-4)


def test_screening_starts_at_the_linearised_worst_corner():
    th = ca.MX.sym("th", 3)
    e = ca.vertcat(2.0 + th[0] - th[1], 1.0 - th[2])
    fun = ca.Function("E", [th], [e])
    family = toy_family(fun)
    family = EntryFamily(family.objective, family.values, family.q_table, family.constant,
                         family.labels, ca.Function("S", [th], [e, ca.jacobian(e, th)]), (0, 1))
    box = _toy_box(3)
    starts = screen_starts(family, box, box.nominal, n=2)
    assert [s.entry for s in starts] == [1, 0]  # entry 1 predicts 0.0, entry 0 predicts 1.0
    np.testing.assert_allclose(starts[0].theta, [0.5, 0.5, 1.0])
    np.testing.assert_allclose(starts[1].theta, [0.0, 1.0, 0.5])


# --- the paper model -----------------------------------------------------------------------


def test_monotone_multiplier_worst_case_is_its_adverse_bound(paper_problem):
    """One multiplier, windward C_SI: more interference pushes the strap-on away, so the
    worst case is its lower bound; the NLP must find it from nominal. The estimate
    reading: its windward minimum comes after release, where the aero acts (with the
    inferred reading both minima sit at release, where no multiplier matters)."""
    problem = load_problem(PROBLEMS / "paper_4deg_estimate.yaml", [
        "uncertainty.aero=false",
        "uncertainty.parameters=[{parameter: strapons.windward.aero.multipliers.C_SI, "
        "low: 0.6, high: 1.3}]",
        "simulation.compiled=false",
    ])
    setup = build_search(problem)
    result = multistart(setup.nlp, setup.family, setup.box,
                        [Start(setup.box.nominal, "nominal")])
    assert result.best.success
    assert result.best.theta[0] == pytest.approx(0.6, abs=1e-6)
    at_bound = setup.family.evaluate(np.array([0.6])).min()
    assert result.best.value == pytest.approx(at_bound, abs=1e-9)
    assert result.best.value < setup.family.evaluate(np.array([1.3])).min()


def test_nlp_is_no_worse_than_corners_and_samples(two_column_problem, two_column_model):
    setup = build_search(two_column_problem, WINDOW, model=two_column_model)
    box, family = setup.box, setup.family
    rng = np.random.default_rng(7)
    corners = box.corners()[rng.choice(1024, 24, replace=False)]
    samples = box.latin_hypercube(16, seed=5)
    checks = family.evaluate_many(np.vstack([corners, samples])).min(axis=1)
    result = multistart(setup.nlp, family, box, [Start(box.nominal, "nominal"),
                                                 Start(samples[0], "sample")])
    assert not result.all_failed
    assert result.best.value <= checks.min() + 1e-6  # IPOPT's tol 1e-6
    # Every start ends at the same worst case to 1 mm; since the nozzles joined the surface
    # the leeward multipliers barely move the windward window metric, and IPOPT may stop on
    # its iteration limit in that flat direction, so only the polished start must converge.
    assert result.n_at_best >= 1
    assert max(s.value for s in result.starts) - result.best.value < 1e-3
    # and it is (to 1e-4 m) the paper's heuristic corner: the effects are nearly linear
    heuristic = np.where([n.startswith("strapons.windward.") for n in box.names],
                         [1.25, 0.75, 1.25, 1.25, 0.75] * 2, result.best.theta)
    assert result.best.value <= family.evaluate(heuristic).min() + 1e-6
    assert result.best.value == pytest.approx(family.evaluate(heuristic).min(), abs=1e-4)


def test_ad_gradient_matches_central_differences(paper_problem, paper_model):
    box = uncertainty_box(paper_problem, paper_model)
    tight = IntegratorSettings(rtol=1e-12, atol=1e-12, method="bdf", iteration="newton")
    ev = make_evaluator(paper_model, output_grid(paper_problem.simulation), box.names, tight)
    outputs = core_clearances(paper_model)  # leeward, windward
    point = ev.point_function(outputs)
    q_w = np.array([0.5, 0.0, 1.0])  # windward clearance at 0.5 s: the metric's active entry
    np.testing.assert_array_equal(ev.selector(outputs, outputs[1], 0.5), q_w)
    theta = np.array([1.1, 0.9, 1.2, 0.8, 1.05, 1.15, 0.85, 1.2, 0.95, 0.9])
    _, g_ad = ev.value_and_gradient(outputs, outputs[1], 0.5, theta)
    # the integrator's noise (rtol 1e-12) dominates the differences below h = 1e-3: the
    # relative error measured 1.1e-5 at h = 1e-4, 2.4e-6 at 3e-4, 6e-7 at 1e-3
    h = 1e-3
    g_fd = np.array([(float(point(theta + h * e, q_w)) - float(point(theta - h * e, q_w)))
                     / (2 * h) for e in np.eye(len(box))])
    scale = np.abs(g_fd).max()
    assert np.abs(g_ad - g_fd).max() <= 1e-5 * scale
    assert np.linalg.norm(g_ad - g_fd) <= 1e-5 * np.linalg.norm(g_fd)


# --- the margin bisection (toy) ------------------------------------------------------------


def _step(s: float, value: float) -> MarginStep:
    return MarginStep(s, value, np.array([s]), value < 0.0, True)


def test_margin_bisection_finds_the_root():
    result = robustness_margin(lambda s: _step(s, 0.5 - s ** 2), 0.25, 3.0, 1e-3)
    assert result.bounded
    assert result.margin <= math.sqrt(0.5) <= result.s_collision
    assert result.s_collision - result.margin <= 1e-3


def test_margin_quick_checks_are_verified_and_corrected():
    quick_calls, full_calls = [], []

    def quick(s: float) -> MarginStep:  # optimistic: misses failures below s = 0.9
        quick_calls.append(s)
        return MarginStep(s, 0.81 - s ** 2, np.array([s]), s > 0.9, False)

    def full(s: float) -> MarginStep:  # the truth: fails above sqrt(0.5)
        full_calls.append(s)
        return _step(s, 0.5 - s ** 2)

    result = robustness_margin(full, 0.25, 3.0, 1e-3, quick=quick)
    assert result.margin <= math.sqrt(0.5) <= result.s_collision
    assert result.s_collision - result.margin <= 1e-3
    assert not result.at_margin.collision and result.at_margin.converged
    assert quick_calls and full_calls


def test_margin_unbounded_and_unconverged():
    result = robustness_margin(lambda s: _step(s, 1.0), 0.25, 3.0)
    assert not result.bounded and result.margin == 3.0
    assert "no failure" in result.as_dict(("p",))["note"]
    with pytest.raises(NumericalFailure, match="did not converge"):
        robustness_margin(lambda s: MarginStep(s, 1.0, np.array([s]), False, False), 0.25)
    # free everywhere, but the search stops converging above s = 0.5: not shown free there
    result = robustness_margin(lambda s: MarginStep(s, 1.0, np.array([s]), False, s < 0.5),
                               0.25, 3.0, 1e-3)
    assert result.margin <= 0.5 <= result.s_collision <= 0.5 + 1e-3
    assert result.at_collision.reason == UNVERIFIED and not result.at_margin.collision


# --- the study ------------------------------------------------------------------------------


class _Recorder:
    """A Progress that records every bar's label, total and updates."""

    def __init__(self):
        self.bars = []

    def task(self, label, total=None):
        bar = {"label": label, "total": total, "done": 0, "closed": False}
        self.bars.append(bar)

        class _Bar:
            def update(self, n=1):
                bar["done"] += n

            def close(self):
                bar["closed"] = True
        return _Bar()

    def note(self, text):
        self.notes = [*getattr(self, "notes", []), text]


def test_study_on_a_small_box(short_problem, tmp_path):
    progress = _Recorder()
    res = run_worst_case(short_problem, WorstCaseOptions(n_samples=32), progress)
    with pytest.raises(dataclasses.FrozenInstanceError):
        res.margin = None
    s = summary_entries(res)
    worst, verified = s["worst_min_clearance_m"], s["verified_min_clearance_m"]
    assert worst == res.worst_value and verified == res.verified.value
    # corners and samples are evaluated with the search integrator, as the NLP ...
    for key in ("corners_min_clearance_m", "sampled_min_clearance_m"):
        assert worst <= s[key] + 1e-7, key
    # ... nominal and heuristic are re-simulated accurately, as the verified optimum
    for key in ("heuristic_min_clearance_m", "nominal_min_clearance_m"):
        assert verified <= s[key] + 1e-5, key
    assert s["corners"]["exhaustive"] and s["corners"]["n"] == 16
    assert abs(verified - worst) < 1e-4
    assert s["solver"]["starts_at_best"] >= 1 and s["solver"]["failed_starts"] == 0
    # the windward mass: heavier strap-on, slower gap build-up -> worst at the upper bound?
    # (either way it must sit on a bound or be reported interior with lam_x ~ 0)
    for name, b in s["active_bounds"].items():
        assert b["bound"] in ("lower", "upper", "interior"), name
    g = s["sensitivities"]["nominal"]["gradient_m_per_unit"]
    assert set(g) == set(s["multipliers"]) == set(s["box"])
    assert s["robustness_margin"] is None  # no aero multipliers in this box
    json.dumps(s, default=float)
    # the trajectories the report needs are in the result: the verified value is theirs,
    # the grid hazard metric (minimum of the windward clearance over its interval)
    hz = res.hazard["worst"]
    assert res.verified.value == pytest.approx(
        min(b.grid_min_clearance_m for b in hz.bodies), abs=1e-12)
    assert res.strapon_of(res.verified) == "windward"
    assert s["min_clearance_m"] == hz.min_clearance_m and s["metric"]["objective"] == \
        "min_clearance_m"
    assert set(s["aero_validity"]) >= {"nominal", "heuristic", "worst"}
    # progress: one bar each for corners, samples and the multistart, each run to its total
    bars = {b["label"]: b for b in progress.bars}
    assert set(bars) >= {"corners", "samples", "multistart"}
    assert bars["corners"]["done"] == bars["corners"]["total"] == 16
    assert bars["samples"]["done"] == bars["samples"]["total"] == 32
    assert bars["multistart"]["done"] == len(res.search.starts)
    assert all(b["closed"] for b in progress.bars)
    # the report: files, summary entries and the answer on the console
    written = write_worst_case(res, tmp_path)
    assert written["files"] and all((tmp_path / f).stat().st_size > 0 for f in written["files"])
    lines = console_worst_case(res)
    # the headline is the verified worst point's verdict, from its hazard metric
    assert lines[0].endswith(f"{hz.verdict if hz.verdict != 'collision' else 'COLLISION'}, "
                             f"min clearance {hz.min_clearance_m:.4f} m")
    assert s["collision"] is hz.collision and s["verdict"] == hz.verdict
    assert s["status"] == res.status == "converged" and s["earliest_contact_s"] is None
    search = next(i for i, ln in enumerate(lines) if ln.startswith("search: "))
    assert f"{verified:.4f} m, windward" in lines[search]
    assert f"t = {res.verified.t:.3f} s" in lines[search]
    assert f"{s['nominal_min_clearance_m']:.4f}" in lines[search + 1]
    assert f"{s['heuristic_min_clearance_m']:.4f}" in lines[search + 1]
    assert any("robustness margin" in ln for ln in lines)


def test_study_fails_rather_than_report_an_unconverged_search(short_problem):
    opts = WorstCaseOptions(n_samples=0, corners=False, n_lhs_starts=0, n_screen_starts=0,
                            ipopt={"ipopt.max_iter": 1})
    with pytest.raises(NumericalFailure, match="did not converge"):
        run_worst_case(short_problem, opts)


@pytest.mark.slow
def test_cli_on_the_paper_problem(tmp_path):
    """The estimate reading (its nominal collides)."""
    out = tmp_path / "wc"
    assert main(["worst-case", str(PROBLEMS / "paper_4deg_estimate.yaml"), "--out",
                 str(out)]) == 0
    s = json.loads((out / "summary.json").read_text())
    for key in ("command", "problem", "version", "elapsed_s", "collision", "min_clearance_m",
                "bodies", "worst_min_clearance_m", "multipliers", "nominal_min_clearance_m",
                "heuristic_min_clearance_m", "corners_min_clearance_m",
                "sampled_min_clearance_m", "verified_min_clearance_m", "robustness_margin",
                "solver"):
        assert key in s, key
    assert s["corners"]["exhaustive"] and s["corners"]["n"] == 1024
    worst = s["worst_min_clearance_m"]
    assert worst <= min(s["heuristic_min_clearance_m"], s["corners_min_clearance_m"],
                        s["sampled_min_clearance_m"]) + 1e-6
    assert worst < s["nominal_min_clearance_m"] - 0.05
    # the paper's configuration collides nominally (the windward nose into the core's aft
    # end): no widening of the box is collision-free, the margin is none
    assert s["collision"] and s["hazard"]["nominal"]["collision"]
    m = s["robustness_margin"]
    assert m["s"] is None and m["nominal_collides"] and m["s_collision"] == 0.0
    assert s["metric"]["objective"] == "min_clearance_m"
    assert set(s["aero_validity"]) >= {"nominal", "heuristic", "worst"}
    for fig in ("lateral_gap.png", "trace.png", "tornado.png"):
        assert (out / fig).stat().st_size > 10_000


def test_tornado_chart(tmp_path):
    from sepcasadi.report.tornado import panel_from_gradient, tornado

    names = ("strapons.windward.aero.multipliers.C_SI", "strapons.leeward.mass")
    panel = panel_from_gradient(1.7, names, np.array([0.2, -1e-4]), np.array([1.0, 2000.0]),
                                np.array([0.75, 1800.0]), np.array([1.25, 2200.0]))
    np.testing.assert_allclose(panel.to_lower, [-0.05, 0.02])
    np.testing.assert_allclose(panel.to_upper, [0.05, -0.02])
    tornado({"at nominal": panel}, tmp_path / "t.png")
    assert (tmp_path / "t.png").stat().st_size > 5_000


@pytest.mark.slow
def test_compiled_evaluator_matches_the_vm(paper_problem, paper_model):
    box = uncertainty_box(paper_problem, paper_model)
    grid = output_grid(paper_problem.simulation)
    vm = make_evaluator(paper_model, grid, box.names)
    c = make_evaluator(paper_model, grid, box.names, backend="compiled")
    theta = np.array([1.2, 0.8, 1.1, 0.9, 1.0, 1.25, 0.75, 1.2, 1.1, 0.8])
    outputs = core_clearances(paper_model)
    win = range(100, 171)
    np.testing.assert_allclose(np.array(c.history_function(outputs, win)(theta)),
                               np.array(vm.history_function(outputs, win)(theta)), atol=1e-9)
    grads = [ev.value_and_gradient(outputs, outputs[1], 0.5, theta)[1] for ev in (vm, c)]
    np.testing.assert_allclose(grads[1], grads[0], atol=1e-7 * np.abs(grads[0]).max())


def test_non_physical_box_bound_is_a_problem_error(paper_model):
    bad = ["uncertainty.parameters=[{parameter: strapons.windward.mass, low: -5, high: 2200}]"]
    with pytest.raises(ProblemError, match=r"uncertainty\.parameters\.0\.low: .*non-physical"):
        uncertainty_box(load_problem(PROBLEMS / "paper_4deg.yaml", bad), paper_model)


def _blow_up_family() -> EntryFamily:
    """Entries of ``dx/dt = th x^2, x(0) = 1`` at t = 0.5 and 0.9: fails for th >= 1/0.9."""
    x, th = ca.SX.sym("x"), ca.SX.sym("th")
    integ = ca.integrator("blow", "cvodes", {"x": x, "p": th, "ode": th * x ** 2}, 0.0,
                          [0.5, 0.9], {"max_num_steps": 2000, "abstol": 1e-10, "reltol": 1e-10})
    t = ca.MX.sym("t")
    xf = integ(x0=1.0, p=t)["xf"]
    entries = ca.Function("E", [t], [(10.0 - xf).T])
    return toy_family(entries)


def test_a_failing_run_is_a_failure_not_a_crash():
    family = _blow_up_family()
    ok, bad = np.array([0.5]), np.array([1.5])  # x(0.9) = 1 / (1 - 0.9 th): blows up at 1.5
    np.testing.assert_allclose(family.evaluate(ok), [10 - 1 / 0.75, 10 - 1 / 0.55], rtol=1e-6)
    with pytest.raises(NumericalFailure):
        family.evaluate_many(np.array([ok, bad]), threads=1)
    values = family.evaluate_many(np.array([ok, bad, ok]), threads=1, failed=-np.inf)
    assert np.isfinite(values[[0, 2]]).all() and np.all(values[1] == -np.inf)
    # the margin's probe: a point whose run fails fails the widening, for that reason
    box = UncertainBox(("th",), np.array([0.0]), np.array([0.5]), np.array([0.25]),
                       ("parameter",))
    nlp = build_worst_case_nlp(family.objective, box, family.q_table[0])
    search = MarginSearch(family, family, nlp, box, directions=[np.array([1.0])],
                          theta_other=np.array([0.25]))
    step = search.step(0.5, 1.0, bad, True, "toy")
    assert step.collision and step.reason == INTEGRATION_FAILED
    assert not search.step(0.5, 1.0, ok, True, "toy").collision

