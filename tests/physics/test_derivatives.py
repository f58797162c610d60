"""CasADi derivatives of the right-hand side against central finite differences.

Reference: central differences of the model's own f, evaluated numerically,
at a randomly perturbed state of the paper problem (every force on, springs
still pushing). The algorithmic derivatives df/dx and df/dp (``ca.jacobian``
of the model's Function, as the NLPs and sensitivities use them) must agree.
"""

from __future__ import annotations

from collections.abc import Callable

import casadi as ca
import numpy as np
import pytest

from sepcasadi import names
from sepcasadi.model.build import build_model
from sepcasadi.model.model import Model

# typical magnitude of each state, per body: position, velocity, quaternion, rate
STATE_UNITS = np.array([1.0] * 3 + [1.0] * 3 + [1.0] * 4 + [0.1] * 3)
# random perturbation of the initial state, per body (the quaternion off the unit
# sphere too, so the derivative of its stabilising term is checked)
STATE_PERTURBATION = np.array([0.01] * 3 + [0.5] * 3 + [0.005] * 4 + [0.05] * 3)


def central_differences(fun: Callable[[np.ndarray], np.ndarray], z: np.ndarray,
                        steps: np.ndarray) -> np.ndarray:
    """Jacobian of ``fun`` at ``z`` by central differences, one column per entry of z.

    Parameters
    ----------
    fun
        Vector function of a vector.
    z
        Point.
    steps
        Step of each entry of z.
    """
    cols = []
    for i, h in enumerate(steps):
        dz = np.zeros_like(z)
        dz[i] = h
        cols.append((fun(z + dz) - fun(z - dz)) / (2 * h))
    return np.column_stack(cols)


def scaled_error(exact: np.ndarray, approx: np.ndarray) -> float:
    """Largest difference of two Jacobians relative to the largest entry of its row.

    Both Jacobians are given already scaled by the typical size of each
    variable (columns), so every row compares derivatives of one equation on
    a common footing.
    """
    row = np.abs(exact).max(axis=1)
    assert np.all(row > 0)
    return float((np.abs(exact - approx) / row[:, None]).max())


@pytest.fixture(scope="module")
def model(paper_problem) -> Model:
    """The paper problem's model."""
    return build_model(paper_problem)


@pytest.fixture(scope="module")
def point(model) -> tuple[float, np.ndarray, np.ndarray]:
    """(t, x, p): a perturbed state near separation at nominal parameters."""
    rng = np.random.default_rng(2024)
    p = model.params.nominal()
    x0 = np.array(model.x0(p)).ravel()
    nb = len(model.body_names)
    x = x0 + np.tile(STATE_PERTURBATION, nb) * rng.uniform(-1.0, 1.0, x0.size)
    return 0.02, x, p


def _jacobians(model: Model, t: float, x: np.ndarray, p: np.ndarray):
    """df/dx and df/dp by CasADi AD of the model's Function."""
    ts = ca.SX.sym("t")
    xs = ca.SX.sym("x", model.f.size1_in(1))
    ps = ca.SX.sym("p", model.f.size1_in(2))
    f = model.f(ts, xs, ps)
    jac = ca.Function("f_jacobians", [ts, xs, ps], [ca.jacobian(f, xs), ca.jacobian(f, ps)])
    return (np.array(m) for m in jac(t, x, p))


def test_springs_are_pushing_at_the_test_point(model, point):
    t, x, p = point
    y = np.array(model.outputs(t, x, p)).ravel()
    outputs = model.output_table.names
    for s in model.strapon_names:
        assert y[outputs.index(names.output(s, "spring_force"))] > 1e5  # well inside the stroke


def test_df_dx_matches_central_differences(model, point):
    t, x, p = point
    jx, _ = _jacobians(model, t, x, p)
    scale = np.maximum(np.abs(x), np.tile(STATE_UNITS, len(model.body_names)))
    fd = central_differences(lambda z: np.array(model.f(t, z, p)).ravel(), x, 1e-5 * scale)
    assert scaled_error(jx * scale, fd * scale) < 1e-6  # measured 1e-10


def test_df_dp_matches_central_differences(model, point):
    t, x, p = point
    _, jp = _jacobians(model, t, x, p)
    scale = np.maximum(np.abs(p), 1e-2)
    fd = central_differences(lambda z: np.array(model.f(t, x, z)).ravel(), p, 1e-5 * scale)
    # rows of the position equations do not depend on p at all (dr/dt = C^T v)
    rows = np.abs(jp).max(axis=1) > 0
    assert np.abs(fd[~rows]).max() == 0.0
    assert scaled_error((jp * scale)[rows], (fd * scale)[rows]) < 1e-6  # measured 1e-10
    # the parameters that matter most do enter: mass, inertia, springs, aero, thrust
    names = model.params.names
    for name in ("strapons.windward.mass", "strapons.windward.inertia_B[1,1]",
                 "strapons.windward.springs.0.stiffness",
                 "strapons.windward.aero.free_body.C_YM.slope", "core.thrust.force_B[0]",
                 "environment.dynamic_pressure"):
        assert np.abs(jp[:, names.index(name)]).max() > 0, name
