"""The CasADi model against an independent numpy implementation of the same equations.

``benchmarks/numpy_model/`` is written from the equations (paper Eqs. 1, 2,
attitude quaternion kinematics, springs with the softplus end of contact,
thrust and tail-off, gravity, the paper's aerodynamics), without CasADi,
reading its numbers by name from the parameter vector. Checked here:

- the right-hand sides agree to ~1e-10 relative at random states, at the
  nominal parameters and at perturbed ones (products of inertia, stack rates,
  sideslip, multipliers, thrust tables, a spring off the outward line, the
  other interference law, a wide contact smoothing that puts many springs in
  their end-of-stroke transition);
- the sideslip, coefficients and gaps agree with the model's outputs;
- the zero-gap interference (Table 1 calibration column minus the free-body
  value there) is reproduced independently;
- whole trajectories agree: scipy DOP853 on the numpy model against CVODES on
  the CasADi model (two models and two integrators), both at tight tolerance,
  to 1e-6 m in positions and clearances, also for a strap-on that tumbles
  through and past 90 deg of pitch.
"""

from __future__ import annotations

import importlib.util
import math
import sys

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from sepcasadi import names
from sepcasadi.model.build import build_model
from sepcasadi.problem.loader import load_problem
from sepcasadi.runtime.simulate import output_grid, simulate
from tests.conftest import PROBLEMS, ROOT


def _load_numpy_model():
    """Import the package ``benchmarks/numpy_model`` by path (it has no side effects)."""
    name = "sepcasadi_benchmarks_numpy_model"
    if name in sys.modules:
        return sys.modules[name]
    folder = ROOT / "benchmarks" / "numpy_model"
    spec = importlib.util.spec_from_file_location(name, folder / "__init__.py",
                                                  submodule_search_locations=[str(folder)])
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module  # dataclasses resolve their module through sys.modules
    spec.loader.exec_module(module)
    return module


nm = _load_numpy_model()

VARIANT = [
    "core.thrust.table={time: [0.0, 0.5, 1.0], factor: [1.0, 0.4, 0.0]}",
    "strapons.leeward.tail_off.table={time: [0.0, 0.3], factor: [1.0, 0.0]}",
    "strapons.windward.springs.1.direction_C=[0.0, 0.6, 0.8]",
    "strapons.leeward.aero.interference.law=inverse_square",
    "strapons.windward.aero.interference.law=inverse_square",
    "strapons.leeward.aero.free_body.form=linear",
    "strapons.leeward.aero.free_body.linear={C_S: {intercept: 0.02, slope: -1.5},"
    " C_YM: {intercept: -0.05, slope: -6.0}, fitted_range_deg: [-6.0, 3.0]}",
    "strapons.windward.aero.moment_reference_x=1.5",
    "strapons.windward.aero.damping.C_mq=-150.0",
    "strapons.windward.aero.multipliers={C_SF: 1.25, C_SI: 0.75, C_YMF: 1.25, C_YMI: 0.75,"
    " C_A: 1.1}",
    "stack_rates_deg_s=[1.0, -2.0, 0.5]",
    "environment.sideslip_deg=1.5",
    "core.inertia_B=[[2600.0, 50.0, -30.0], [50.0, 7.6e5, 1000.0], [-30.0, 1000.0, 7.6e5]]",
    "strapons.windward.inertia_B=[[450.0, 5.0, 3.0], [5.0, 16900.0, 50.0],"
    " [3.0, 50.0, 16850.0]]",
    "simulation.contact_smoothing=0.005",
    "environment.dynamic_pressure_model=constant",
]


# the leeward strap-on's tail-off moment 23 times Table 2's: it pitches nose-out
# through 90 deg (3-2-1 theta at the singularity) and on to a 160 deg opening
TUMBLING = ["strapons.leeward.tail_off.yawing_moment=30000.0"]


@pytest.fixture(scope="module")
def tumbling():
    """The paper case (estimate reading) with a strap-on that tumbles past 90 deg of pitch."""
    problem = load_problem(PROBLEMS / "paper_4deg_estimate.yaml", TUMBLING)
    model = build_model(problem)
    return problem, model, nm.NumpyModel.from_model(problem, model)


@pytest.fixture(scope="module")
def nominal(paper_problem):
    """Problem, CasADi model and numpy model of the paper case, nominal parameters."""
    model = build_model(paper_problem)
    return paper_problem, model, nm.NumpyModel.from_model(paper_problem, model)


@pytest.fixture(scope="module")
def variant():
    """The paper case with every optional structure switched on and numbers perturbed."""
    problem = load_problem(PROBLEMS / "paper_4deg.yaml", VARIANT)
    model = build_model(problem)
    return problem, model, nm.NumpyModel.from_model(problem, model)


def _random_states(x0: np.ndarray, n: int, seed: int) -> list[np.ndarray]:
    """States around x0: positions within a spring stroke, attitudes (quaternions a
    little off the unit sphere too), velocities, rates."""
    rng = np.random.default_rng(seed)
    scale = np.tile(np.r_[[0.06] * 3, [3.0] * 3, [0.1] * 4, [0.5] * 3], x0.size // nm.N_STATE)
    return [x0 + scale * rng.uniform(-1, 1, x0.size) for _ in range(n)]


def _end_of_stroke_states(x0: np.ndarray, problem, width: float, seed: int) -> list[np.ndarray]:
    """Strap-ons moved out to the end of their springs' stroke (softplus transition)."""
    rng = np.random.default_rng(seed)
    states = []
    for _ in range(6):
        x = x0.copy()
        for i, s in enumerate(problem.strapons.values(), start=1):
            stroke = s.springs[0].compression
            n = nm.N_STATE
            x[n * i:n * i + 3] += np.array(s.outward_C) * (stroke + width * rng.uniform(-3, 3))
            x[n * i + 7:n * i + 10] += rng.uniform(-5e-6, 5e-6, 3)
        states.append(x)
    return states


def _assert_rhs_agree(model, numpy_model, states, times, p) -> None:
    """Each block of dx/dt (position, velocity, quaternion, rates of each body) agrees
    to 1e-10 of the block's magnitude."""
    blocks = [(nm.N_STATE * i + lo, nm.N_STATE * i + hi) for i in range(len(model.body_names))
              for lo, hi in ((0, 3), (3, 6), (6, 10), (10, 13))]
    for x in states:
        for t in times:
            a = np.array(model.f(t, x, p)).ravel()
            b = numpy_model.rhs(t, x)
            for k, hi in blocks:
                scale = max(np.abs(a[k:hi]).max(), 1e-300)
                err = np.abs(a[k:hi] - b[k:hi]).max() / scale
                assert err <= 1e-10, (
                    f"{model.states.names[k]}..: relative difference {err:.2e} at t={t:g}")


def test_initial_states_agree(nominal, variant):
    for _, model, numpy_model in (nominal, variant):
        x0 = np.array(model.x0(model.params.nominal())).ravel()
        np.testing.assert_allclose(numpy_model.x0(), x0, rtol=0, atol=1e-15)


def test_rhs_agrees_at_random_states_nominal(nominal):
    problem, model, numpy_model = nominal
    p = model.params.nominal()
    x0 = numpy_model.x0()
    states = _random_states(x0, 20, seed=1) + _end_of_stroke_states(
        x0, problem, problem.simulation.contact_smoothing, seed=2)
    _assert_rhs_agree(model, numpy_model, states, [0.0, 0.37, 1.5], p)


def test_rhs_agrees_at_random_states_variant(variant):
    problem, model, numpy_model = variant
    p = model.params.nominal()
    x0 = numpy_model.x0()
    states = _random_states(x0, 20, seed=3) + _end_of_stroke_states(
        x0, problem, problem.simulation.contact_smoothing, seed=4)
    # times before, inside and after the thrust tables
    _assert_rhs_agree(model, numpy_model, states, [0.0, 0.1, 0.45, 0.8, 2.0], p)


def test_rhs_agrees_at_random_parameters(nominal):
    """Any p, not just the nominal one: the numpy model reads every entry by name."""
    problem, model, _ = nominal
    rng = np.random.default_rng(5)
    p0 = model.params.nominal()
    names = model.params.names
    for _ in range(3):
        p = p0 * rng.uniform(0.8, 1.2, p0.size)
        for i, name in enumerate(names):
            if "outward_C" in name or "direction_C" in name:
                p[i] = p0[i]  # keep unit vectors
            elif "inertia_B" in name and name[-4] != name[-2]:  # products of inertia
                j, k = int(name[-4]), int(name[-2])
                diag = [p[names.index(f"{name[:-5]}[{m},{m}]")] for m in (j, k)]
                p[i] = rng.uniform(-0.05, 0.05) * math.sqrt(diag[0] * diag[1])
            elif name.startswith("stack_rates") or name == "environment.sideslip":
                p[i] = rng.uniform(-0.03, 0.03)
        numpy_model = nm.NumpyModel.from_model(problem, model, p)
        x0 = numpy_model.x0()
        np.testing.assert_allclose(x0, np.array(model.x0(p)).ravel(), rtol=1e-14, atol=1e-15)
        _assert_rhs_agree(model, numpy_model, _random_states(x0, 5, seed=6), [0.2], p)


def test_aero_outputs_agree(nominal, variant):
    """Sideslip, coefficients and gaps of the numpy aero model against the model outputs."""
    for _, model, numpy_model in (nominal, variant):
        p = model.params.nominal()
        tab = model.output_table
        for x in _random_states(numpy_model.x0(), 10, seed=7):
            y = np.array(model.outputs(0.3, x, p)).ravel()
            C_CL = nm.dcm_quaternion(x[6:10])
            for i, s in enumerate(numpy_model.strapons, start=1):
                xi = x[nm.N_STATE * i:nm.N_STATE * (i + 1)]
                rel_C = C_CL @ (xi[0:3] - x[0:3])
                rel0_C = s.body.cg_L0 - numpy_model.core.cg_L0
                _, _, diag = numpy_model.aero_loads(s, nm.dcm_quaternion(xi[6:10]), xi[3:6],
                                                    rel_C, rel0_C)
                for key, out in (("beta", "beta"), ("C_S", "C_S"), ("C_YM", "C_YM"),
                                 ("C_A", "C_A"), ("d", "gap_opened"), ("dx", "fall_aft")):
                    got = y[tab.index(names.output(s.name, out))]
                    assert got == pytest.approx(diag[key], rel=1e-10, abs=1e-13), (s.name, key)


def test_calibration_reproduced(nominal, variant):
    """Zero-gap interference = calibration test minus free body there, in numpy."""
    for problem, model, numpy_model in (nominal, variant):
        p = model.params.nominal()
        y = np.array(model.outputs(0.0, model.x0(p), p)).ravel()
        tab = model.output_table
        for s in numpy_model.strapons:
            ae = s.aero
            cal = min(problem.strapons[s.name].aero.tests, key=lambda tp, a=problem.strapons[
                s.name].aero: abs(tp.incidence_deg - a.calibration_incidence_deg))
            free = nm._free_body(ae, ae.beta_cal)
            for j, (coef, part) in enumerate((("C_S", "C_SI"), ("C_YM", "C_YMI"))):
                test = float(np.mean(getattr(cal, coef).top + getattr(cal, coef).bottom))
                expected = ae.k[part] * (test - free[j])  # zero gap: no decay
                assert y[tab.index(names.output(s.name, part))] == pytest.approx(
                    expected, rel=1e-12, abs=1e-14)


def _two_integrators(problem, model, numpy_model, tol: float):
    """States on the output grid: scipy DOP853 (numpy) and CVODES (CasADi)."""
    grid = output_grid(problem.simulation)
    sol = solve_ivp(numpy_model.rhs, (0.0, grid[-1]), numpy_model.x0(), method="DOP853",
                    t_eval=grid, rtol=tol, atol=tol)
    assert sol.status == 0, sol.message
    sim = problem.simulation.model_copy(update={"rtol": tol, "atol": tol})
    traj = simulate(model, model.params.nominal(), sim)
    return grid, sol.y.T, traj


@pytest.mark.parametrize("case", ["nominal", "variant", "tumbling"])
def test_trajectories_agree(case, request):
    """Independent model + DOP853 against CasADi model + CVODES, both tight."""
    problem, model, numpy_model = request.getfixturevalue(case)
    grid, X_np, traj = _two_integrators(problem, model, numpy_model, tol=1e-12)
    for body in model.body_names:
        cols = [model.states.index(f"{body}.{q}") for q in ("x_L", "y_L", "z_L")]
        dist = np.linalg.norm(X_np[:, cols] - traj.x[:, cols], axis=1)
        assert dist.max() < 1e-6, f"{body}: positions differ by {dist.max():.2e} m"
        cols = [model.states.index(names.state(body, f"q{k}_BL")) for k in range(4)]
        assert np.abs(X_np[:, cols] - traj.x[:, cols]).max() < 1e-7
    Y_np = np.array(model.outputs.map(len(grid))(grid, X_np.T, model.params.nominal())).T
    for s in model.strapon_names:
        k = model.output_table.index(names.clearance(s))
        diff = np.abs(Y_np[:, k] - traj.y[:, k]).max()
        assert diff < 1e-6, f"{names.clearance(s)} histories differ by {diff:.2e} m"
    # the run is not trivially static: the strap-ons have moved out and fallen aft
    assert traj[names.output(model.strapon_names[0], "gap_opened")][-1] > 0.5
    if case == "tumbling":  # and one went over the top: the Euler angles' singularity
        opening = np.degrees(np.abs(traj[names.output("leeward", "opening_angle")]))
        assert opening.max() > 150.0
        assert np.degrees(np.abs(traj[names.output("leeward", "theta")])).max() > 89.0
