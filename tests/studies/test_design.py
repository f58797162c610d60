"""The spring design study against closed forms, its robust certificate, the infeasible
report, the formulation without IPOPT, bad input and the summary's ``--set`` contract.

Closed forms (problems/verification/design_*.yaml): one spring of stiffness k,
compression delta between bodies of reduced mass mu; at release the
extension is delta, the separation velocity v = delta sqrt(k / mu), and the
stored energy k delta^2 / 2 = mu v^2 / 2.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from sepcasadi.cli import main
from sepcasadi.errors import ProblemError
from sepcasadi.model.build import build_model
from sepcasadi.problem.loader import load_problem
from sepcasadi.report.design import console_design, write_design
from sepcasadi.runtime.hazard import hazard_metric
from sepcasadi.runtime.simulate import simulate
from sepcasadi.solvers.design_nlp import DesignFunctions, build_design_nlp
from sepcasadi.studies.design import DesignOptions, run_design

VER = Path(__file__).resolve().parents[2] / "problems" / "verification"
M_CORE, M_STRAPON, DELTA, GAP0 = 8000.0, 2000.0, 0.09, 0.10  # spring_axial.yaml
T_FINAL, REQUIRED_AT_T = 0.2, 0.30  # design_velocity.yaml


def _mu(m_strapon: float) -> float:
    return M_CORE * m_strapon / (M_CORE + m_strapon)


def _least_energy(m_strapon: float) -> float:
    """c(T) = gap0 + delta (1 - pi/2) + v T >= required  ->  E = mu v^2 / 2."""
    v = (REQUIRED_AT_T - GAP0 - DELTA * (1 - math.pi / 2)) / T_FINAL
    return 0.5 * _mu(m_strapon) * v**2


@pytest.fixture(scope="module")
def velocity():
    return run_design(load_problem(VER / "design_velocity.yaml"))


@pytest.fixture(scope="module")
def robust():
    return run_design(load_problem(VER / "design_robust.yaml"))


def test_least_energy_for_a_separation_velocity(velocity):
    assert velocity.feasible
    assert velocity.design.energy == pytest.approx(_least_energy(M_STRAPON), rel=1e-3)
    k = velocity.x[0]
    assert k == pytest.approx(_mu(M_STRAPON) * (2 * _least_energy(M_STRAPON) / _mu(M_STRAPON))
                              / DELTA**2, rel=1e-3)


def test_constraints_hold_on_re_simulation(velocity):
    """The design, re-simulated at tight tolerance, meets its clearance-at-clear need."""
    h = velocity.design.nominal_hazard
    assert min(b.clearance_at_clear_m for b in h.bodies) >= REQUIRED_AT_T - 1e-4
    assert min(b.clearance_at_clear_m for b in h.bodies) == pytest.approx(REQUIRED_AT_T, abs=2e-3)


def test_robust_design_meets_the_margin_at_its_worst_case(robust):
    """Worst case: the heaviest strap-on (c(T) falls with mu); E = mu_max v^2 / 2."""
    assert robust.feasible
    assert len(robust.scenarios) >= 2
    assert robust.steps[0].worst_value < -1e-3  # the nominal-only design fails the box
    assert robust.scenarios[-1][0] == pytest.approx(2400.0)
    assert robust.design.energy == pytest.approx(_least_energy(2400.0), rel=1e-3)
    worst = robust.design.worst_hazard
    assert min(b.clearance_at_clear_m for b in worst.bodies) >= REQUIRED_AT_T - 1e-4


def test_max_margin_within_an_energy_budget():
    """Margin = clearance at release = gap0 + delta, delta = sqrt(2 E_b / k)."""
    r = run_design(load_problem(VER / "design_maxmin.yaml"))
    delta = math.sqrt(2 * 2000.0 / 1.0e6)
    assert r.feasible
    assert r.x[0] == pytest.approx(delta, rel=1e-4)
    assert r.best_margin_m == pytest.approx(GAP0 + delta, abs=1e-4)
    assert r.design.nominal_hazard.min_clearance_m == pytest.approx(GAP0 + delta, abs=1e-4)


def test_margin_beyond_the_bounds_is_reported_infeasible(tmp_path):
    """0.25 m asked, at most gap0 + delta_max = 0.20 m possible: best achievable 0.20 m."""
    r = run_design(load_problem(VER / "design_infeasible.yaml"))
    assert not r.feasible
    assert r.x[0] == pytest.approx(0.1, abs=1e-5)
    assert r.best_margin_m == pytest.approx(GAP0 + 0.1, abs=1e-4)
    assert "INFEASIBLE" in console_design(r)[0]
    out = tmp_path / "out"
    assert main(["design", str(VER / "design_infeasible.yaml"), "--out", str(out), "--quiet"]) == 1
    summary = json.loads((out / "summary.json").read_text())
    assert summary["feasible"] is False
    assert summary["best_margin_m"] == pytest.approx(GAP0 + 0.1, abs=1e-4)


def test_summary_design_reproduces_with_set(velocity, tmp_path):
    """``design`` maps problem-file paths to values: ``--set`` on them gives the design."""
    entries = write_design(velocity, tmp_path)
    for key in ("design", "objective", "required_margin_m", "nominal_min_clearance_m",
                "worst_min_clearance_m", "scenarios", "paper_design", "solver"):
        assert key in entries
    assert (tmp_path / "design_clearance.png").stat().st_size > 0
    overrides = [f"{k}={v!r}" for k, v in entries["design"].items()]
    problem = load_problem(VER / "design_velocity.yaml", overrides)
    model = build_model(problem)
    traj = simulate(model, model.params.nominal(), problem.simulation)
    assert hazard_metric(traj).min_clearance_m == pytest.approx(
        entries["nominal_min_clearance_m"], abs=1e-9)
    assert entries["paper_design"]["energy_J"] == pytest.approx(0.5 * 1.0e6 * DELTA**2)


def _toy_functions() -> DesignFunctions:
    """A toy design: clearance x0 - w0 (two entries), energy x0^2, force 2 x0."""
    x, w = ca.MX.sym("x", 1), ca.MX.sym("w", 1)
    clearance = ca.Function("c", [x, w], [ca.vertcat(x - w, 1e6 + 0 * x), x])
    energy = ca.Function("e", [x], [x**2])
    forces = ca.Function("f", [x], [2 * x])
    return DesignFunctions(clearance, energy, forces, np.array([0.0]), np.array([10.0]))


def test_formulation_built_without_solving():
    """Constraint rows: 2 entries per scenario, one force row; the solution x = r + w_max."""
    nlp = build_design_nlp(_toy_functions(), np.array([[0.5], [1.5]]), "energy",
                           force_limit=100.0)
    assert len(nlp.lbg) == 2 * 2 + 1
    assert np.all(nlp.lbg[:4] == 0) and np.all(np.isinf(nlp.ubg[:4]))
    assert nlp.ubg[4] == 1.0
    sol = nlp.solve(np.array([5.0]), required=0.2)
    assert sol.success and sol.x[0] == pytest.approx(1.7, abs=1e-5)
    with pytest.raises(ValueError, match="kind"):
        build_design_nlp(_toy_functions(), np.array([[0.0]]), "cheapest")


def test_max_margin_formulation_with_a_force_budget():
    """max t s.t. x - w >= t, 2 x <= 6: x = 3, margin 3 - w."""
    nlp = build_design_nlp(_toy_functions(), np.array([[1.0]]), "max_margin", budget_force=6.0)
    sol = nlp.solve(np.array([1.0]))
    assert sol.x[0] == pytest.approx(3.0, abs=1e-5)
    assert sol.t == pytest.approx(2.0, abs=1e-5)


def test_pattern_matching_nothing_is_a_problem_error():
    problem = load_problem(VER / "design_velocity.yaml",
                           ["design.variables.0.parameters=['strapons.booster.springs.9.*']"])
    with pytest.raises(ProblemError, match=r"design.variables.0.parameters.0: no model"):
        run_design(problem)


def test_max_margin_without_budget_is_refused_on_load():
    with pytest.raises(ProblemError, match="budget"):
        load_problem(VER / "design_velocity.yaml", ["design.objective=max_margin"])


def _cliff_functions() -> DesignFunctions:
    """Clearance 0.5 + 0.01 (x - 5) for x above 4, falling to -1 below (a 0.04-wide cliff)."""
    x, w = ca.MX.sym("x", 1), ca.MX.sym("w", 1)
    step = 1 / (1 + ca.exp(-50 * (x - 4)))
    c = (0.5 + 0.01 * (x - 5)) * step - (1 - step) + 0 * w
    clearance = ca.Function("c", [x, w], [c, x])
    return DesignFunctions(clearance, ca.Function("e", [x], [x**2]),
                           ca.Function("f", [x], [2 * x]), np.array([0.0]), np.array([10.0]))


def test_trust_region_solve_finds_the_edge_of_a_clearance_cliff():
    """Least x**2 with the clearance >= 0: x* is the cliff's root (bisection on c)."""
    from scipy.optimize import brentq

    from sepcasadi.solvers.design_nlp import trust_region_solve

    def c(x: float) -> float:
        s = 1 / (1 + math.exp(-50 * (x - 4)))
        return (0.5 + 0.01 * (x - 5)) * s - (1 - s)

    x_star = brentq(c, 3.0, 5.0, xtol=1e-12)
    nlp = build_design_nlp(_cliff_functions(), np.array([[0.0]]), "energy")
    assert not nlp.solve(np.array([9.0])).success  # plain IPOPT jumps over the cliff
    sol = trust_region_solve(nlp, np.array([9.0]))
    assert sol.success
    assert sol.x[0] == pytest.approx(x_star, abs=1e-5)


def test_trade_curve_points_against_the_closed_form():
    """Margin r = 0.10 m + delta (design_infeasible.yaml's bounds, delta <= 0.10 m): least
    energy k (r - 0.10)^2 / 2 at each r, every point converged."""
    sets = ["design.requirements.min_clearance_m=0.15", "design.trade_margins_m=[0.18,0.12]"]
    r = run_design(load_problem(VER / "design_infeasible.yaml", sets), DesignOptions(trade=True))
    assert r.feasible and r.trade_computed and len(r.trade) == 2
    for p, margin in zip(r.trade, (0.18, 0.12), strict=True):
        assert p.feasible and p.optimal and isinstance(p.note, str)
        assert p.required_margin_m == margin
        assert p.energy == pytest.approx(0.5 * 1.0e6 * (margin - GAP0) ** 2, rel=2e-3)
    assert "upper bound" not in "\n".join(console_design(r))


@pytest.mark.parametrize("flag", [False, True])
def test_trade_curve_only_with_the_flag(tmp_path, flag):
    """``design`` solves no trade curve unless ``--trade-curve``; summary.json says which,
    and trade_curve.csv/png are written only when it ran (with its points)."""
    out = tmp_path / "out"
    sets = ["design.requirements.min_clearance_m=0.15", "design.trade_margins_m=[0.18,0.12]"]
    argv = ["design", str(VER / "design_infeasible.yaml"), "--out", str(out), "--quiet"]
    argv += [a for item in sets for a in ("--set", item)] + (["--trade-curve"] if flag else [])
    assert main(argv) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["trade_curve_computed"] is flag
    assert len(summary["trade_curve"]) == (2 if flag else 0)
    assert (out / "trade_curve.csv").exists() is flag
    assert (out / "trade_curve.png").exists() is flag
    assert ("trade_curve.csv" in summary["files"]) is flag
    if flag:
        rows = (out / "trade_curve.csv").read_text().splitlines()
        assert len(rows) == 3  # header and the two margins


def test_trade_curve_flag_without_margins_is_bad_input(tmp_path, capsys):
    out = tmp_path / "out"
    argv = ["design", str(VER / "design_infeasible.yaml"), "--out", str(out), "--quiet",
            "--trade-curve"]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--trade-curve: design.trade_margins_m is empty" in err[0]
    assert not out.exists()


@pytest.mark.slow
def test_trade_curve_point_beyond_the_bounds_is_infeasible_not_a_design():
    sets = ["design.requirements.min_clearance_m=0.15", "design.trade_margins_m=[0.25]"]
    r = run_design(load_problem(VER / "design_infeasible.yaml", sets), DesignOptions(trade=True))
    (p,) = r.trade
    assert not p.feasible and not p.optimal and p.energy is None
    assert "-> infeasible" in console_design(r)[-1]
