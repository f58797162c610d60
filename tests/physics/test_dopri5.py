"""``simulation.integrator: dopri5``: the compiled Dormand-Prince 5(4) of ``simulate``.

Checked here:

- it is scipy's RK45 step for step: on the independent numpy model at the
  same tolerance, the same number of right-hand sides, and states that
  differ by far less than either's error (a different step sequence would
  differ by about the error);
- at the problem's tolerances (1e-10) ``simulate`` with it is within 1e-6 m
  (CG positions and clearance histories) of a tight CVODES BDF reference
  (rtol = atol = 1e-13), for the paper case and for a strap-on that tumbles
  past 90 deg of pitch;
- failures surface as IntegrationError (step limit; non-finite states);
- the evaluator's settings for ``dopri5`` are CVODES Adams (it needs
  derivatives), and without compiled code ``simulate`` runs CVODES Adams.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from sepcasadi import names
from sepcasadi.errors import IntegrationError
from sepcasadi.model.build import build_model
from sepcasadi.problem.loader import load_problem
from sepcasadi.runtime.compiler import find_compiler
from sepcasadi.runtime.dopri5 import compiled_dopri5
from sepcasadi.runtime.settings import IntegratorSettings
from sepcasadi.runtime.simulate import make_integrator, make_simulator, output_grid, simulate
from tests.conftest import PROBLEMS
from tests.physics.test_baseline_agreement import TUMBLING, nm

pytestmark = pytest.mark.skipif(find_compiler() is None, reason="needs a C compiler")


def _dopri5(problem, **update):
    return problem.simulation.model_copy(update={"integrator": "dopri5", "compiled": True,
                                                 **update})


def _reference(problem, model):
    sim = problem.simulation.model_copy(update={"rtol": 1e-13, "atol": 1e-13})
    return simulate(model, model.params.nominal(), sim, settings=IntegratorSettings(
        "cvodes", 1e-13, 1e-13, "bdf", "newton"))


@pytest.mark.parametrize("tol", [1e-6, 1e-8, 6.31e-10])
def test_steps_are_scipys(paper_problem, tol):
    """Same tableau, controller and dense output as scipy's RK45: the same steps.

    The two right-hand sides round differently, so where a step's error norm
    is within rounding of 1 the two may decide differently and part (at
    3e-9, 1e-9, 3e-10 and 1e-10 they do, late in the run, by 0.1-3 times the
    error): checked at tolerances where no decision is that close. Any
    other method or controller differs by about its error everywhere.
    """
    model = build_model(paper_problem)
    numpy_model = nm.NumpyModel.from_model(paper_problem, model)
    grid = output_grid(paper_problem.simulation)
    sol = solve_ivp(numpy_model.rhs, (0.0, grid[-1]), numpy_model.x0(), method="RK45",
                    t_eval=grid, rtol=tol, atol=tol)
    ref = solve_ivp(numpy_model.rhs, (0.0, grid[-1]), numpy_model.x0(), method="DOP853",
                    t_eval=grid, rtol=1e-13, atol=1e-13)
    F = compiled_dopri5(model, grid, tol, tol, 100000)
    p = model.params.nominal()
    out = F(x0=model.x0(ca.DM(p)), p=p)
    X = np.array(out["xf"]).T
    assert int(out["counts"][0]) == sol.nfev  # the same steps, the same rejections
    ours = np.abs(X - sol.y[:, 1:].T).max()
    error = np.abs(ref.y[:, 1:].T - X).max()
    assert error > 1e-7  # the comparison below means something
    assert ours < 1e-3 * error, f"scipy RK45 and ours differ by {ours:.2e} (error {error:.2e})"


@pytest.mark.parametrize("overrides", [[], TUMBLING], ids=["paper", "tumbling"])
def test_accuracy_against_tight_reference(overrides):
    """Problem tolerances: CG positions and clearances within 1e-6 m of CVODES at 1e-13."""
    problem = load_problem(PROBLEMS / "paper_4deg.yaml", overrides)
    model = build_model(problem)
    traj = simulate(model, model.params.nominal(), _dopri5(problem))
    ref = _reference(problem, model)
    for body in model.body_names:
        cols = [model.states.index(f"{body}.{q}") for q in ("x_L", "y_L", "z_L")]
        dist = np.linalg.norm(traj.x[:, cols] - ref.x[:, cols], axis=1).max()
        assert dist < 1e-6, f"{body}: positions differ by {dist:.2e} m"
    for s in model.strapon_names:
        diff = np.abs(traj[names.clearance(s)] - ref[names.clearance(s)]).max()
        assert diff < 1e-6, f"{names.clearance(s)} differs by {diff:.2e} m"
    assert traj[names.output(model.strapon_names[0], "gap_opened")][-1] > 0.5


def test_simulator_and_simulate_agree(paper_problem):
    """The buffered Simulator and the plain call give the same arrays."""
    model = build_model(paper_problem)
    sim = _dopri5(paper_problem)
    p = model.params.nominal()
    a, b = make_simulator(model, sim)(p), simulate(model, p, sim)
    assert np.array_equal(a.x, b.x) and np.array_equal(a.y, b.y)


def test_failures_raise(paper_problem):
    """The step limit and non-finite states end in IntegrationError."""
    model = build_model(paper_problem)
    grid = output_grid(paper_problem.simulation)
    p = model.params.nominal()
    few = compiled_dopri5(model, grid, 1e-10, 1e-10, 10)
    with pytest.raises(RuntimeError):
        few(x0=model.x0(ca.DM(p)), p=p)
    bad = np.array(p, dtype=float)
    bad[:] = np.nan
    with pytest.raises(IntegrationError):
        make_simulator(model, _dopri5(paper_problem))(bad)


def test_settings_and_fallback(paper_problem):
    """Derivative users get CVODES Adams; on the VM simulate runs CVODES Adams."""
    sim = _dopri5(paper_problem)
    s = IntegratorSettings.of(sim)
    assert (s.plugin, s.method, s.iteration) == ("cvodes", "adams", "functional")
    model = build_model(paper_problem)
    assert make_integrator(model, sim.model_copy(update={"compiled": False})).class_name() \
        == "CvodesInterface"
    assert make_integrator(model, sim).class_name() != "CvodesInterface"
