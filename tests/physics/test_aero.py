"""The paper's aerodynamic model: signs, calibration, forms, transfer, q, damping.

Expected values come from the paper (Table 1, its sign statements), from
published closed forms (slender-body theory, Barrowman 1967) or from
independent arithmetic here, never from the code under test.
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest
import yaml

from sepcasadi import names
from sepcasadi.model.aero import table1_check
from sepcasadi.model.aero.calibration import free_body_function
from sepcasadi.model.aero.estimate import fineness_eta, nose_cp_from_tip
from sepcasadi.model.build import build_model
from sepcasadi.problem.loader import load_problem
from sepcasadi.runtime.metrics import beta_validity_warnings
from sepcasadi.runtime.simulate import simulate
from tests.conftest import PROBLEMS
from tests.helpers import pitch_quaternion

PAPER = PROBLEMS / "paper_4deg.yaml"  # the inferred reading (two-column)
CAL = PROBLEMS / "paper_1p2deg.yaml"
ESTIMATE = PROBLEMS / "paper_4deg_estimate.yaml"  # the estimate reading (geometric, finless)
CAL_ESTIMATE = PROBLEMS / "paper_1p2deg_estimate.yaml"
TWO_COLUMN = PROBLEMS / "verification" / "two_column.yaml"
# Table 1 "Average" row as printed in the paper (three digits).
PRINTED = {
    (1.2, "leeward"): {"C_S": 0.272, "C_YM": 0.365},
    (1.2, "windward"): {"C_S": 0.242, "C_YM": 0.400},
    (4.0, "leeward"): {"C_S": 0.267, "C_YM": 0.447},
    (4.0, "windward"): {"C_S": 0.222, "C_YM": 0.772},
}


def _outputs(model, x, p, t=0.0) -> dict[str, float]:
    y = np.array(model.outputs(t, x, p)).ravel()
    return dict(zip(model.output_table.names, y, strict=True))


def _at_x0(path, overrides=()):
    problem = load_problem(path, list(overrides))
    model = build_model(problem)
    p = model.params.nominal()
    return problem, model, p, _outputs(model, model.x0(p), p)


def _far_state(model, p, strapon: str, theta: float, lateral: float = 40.0) -> np.ndarray:
    """x0 with ``strapon`` moved ``lateral`` m outward and pitched by ``theta``."""
    x = np.array(model.x0(p)).ravel()
    sl = model.state_slice(strapon)
    sign = 1.0 if strapon == "windward" else -1.0
    x[sl.start + 2] += sign * lateral
    x[sl.start + 6:sl.start + 10] = pitch_quaternion(theta)
    return x


@pytest.mark.parametrize("path", [ESTIMATE, PAPER], ids=["estimate", "inferred"])
def test_paper_sign_statements_at_the_test_incidence(path):
    """Paper: "the free-body side-force coefficient for the leeward strap-on is
    favorable to separation ..., while the coefficient for the windward
    strap-on is adverse"; Table 1's zero-gap totals are positive (away).

    The inferred reading (zero intercept) gives the leeward free body a side
    force of -0.007 towards the core at 4 deg, from a slope that the Table 1
    scatter cannot tell from zero (paper_4deg.yaml, FREE-BODY READING): only
    the estimate meets the leeward statement, and the test says so."""
    _, _, _, y = _at_x0(path)
    if path == ESTIMATE:
        assert y[names.output("leeward", "C_SF")] > 0.0
    else:
        assert -0.008 < y[names.output("leeward", "C_SF")] < 0.0
    assert y[names.output("windward", "C_SF")] < 0.0
    for s in ("leeward", "windward"):
        assert y[names.output(s, "C_S")] > 0.0
        assert y[names.output(s, "C_S")] == pytest.approx(
            y[names.output(s, "C_SF")] + y[names.output(s, "C_SI")], abs=1e-15)  # Eq. 9
        assert y[names.output(s, "C_YM")] == pytest.approx(
            y[names.output(s, "C_YMF")] + y[names.output(s, "C_YMI")], abs=1e-15)  # Eq. 10


@pytest.mark.parametrize("path", [CAL, CAL_ESTIMATE], ids=["inferred", "estimate"])
@pytest.mark.parametrize("strapon", ["leeward", "windward"])
def test_calibration_reproduces_the_calibration_column(strapon, path):
    """At 1.2 deg and zero gap the model gives Table 1's averages (to rounding)."""
    _, _, _, y = _at_x0(path)
    for c, printed in PRINTED[(1.2, strapon)].items():
        assert y[names.output(strapon, c)] == pytest.approx(printed, abs=5.1e-4)


def _yaml_average(path, strapon: str, incidence: float, coefficient: str) -> float:
    """Average of the four Table 1 values as the problem file holds them (read here)."""
    data = yaml.safe_load(path.read_text())
    tests = data["strapons"][strapon]["aero"]["tests"]
    col = next(t for t in tests if t["incidence_deg"] == incidence)[coefficient]
    values = [*col["top"], *col["bottom"]]
    return sum(values) / len(values)


@pytest.mark.parametrize("strapon", ["leeward", "windward"])
def test_inferred_reading_reproduces_both_table1_columns(strapon):
    """The inferred reading: the model's zero-gap C_S and C_YM (its output
    Functions at the initial state) at 1.2 and 4 deg equal the averages of
    the Table 1 values in the file, and the printed averages to rounding."""
    for path, inc in ((CAL, 1.2), (PAPER, 4.0)):
        _, _, _, y = _at_x0(path)
        for c in ("C_S", "C_YM"):
            model = y[names.output(strapon, c)]
            assert model == pytest.approx(_yaml_average(PAPER, strapon, inc, c), abs=1e-12)
            assert model == pytest.approx(PRINTED[(inc, strapon)][c], abs=5.1e-4)


def test_inferred_intercept_does_not_move_the_zero_gap_values():
    """Any free-body intercept reproduces both columns (the calibrated
    interference absorbs it); it only moves load into the free body."""
    base = _at_x0(PAPER)[3]
    shifted = _at_x0(PAPER, [f"strapons.{s}.aero.free_body.two_column_fit.intercept="
                             "{C_S: 0.05, C_YM: -0.1}" for s in ("leeward", "windward")])[3]
    for s in ("leeward", "windward"):
        for c in ("C_S", "C_YM"):
            assert shifted[names.output(s, c)] == pytest.approx(base[names.output(s, c)],
                                                                abs=1e-12)
        assert shifted[names.output(s, "C_SF")] == pytest.approx(
            base[names.output(s, "C_SF")] + 0.05, abs=1e-12)


def test_estimate_misses_the_windward_4deg_yawing_moment():
    """The estimate reading: its 4-deg windward C_YM is -0.044 against the
    test's 0.772 (the miss of 0.82 both problem files quote)."""
    _, _, _, y = _at_x0(ESTIMATE)
    assert y[names.output("windward", "C_YM")] == pytest.approx(-0.044, abs=2e-3)
    assert PRINTED[(4.0, "windward")]["C_YM"] - y[names.output("windward", "C_YM")] \
        == pytest.approx(0.82, abs=5e-3)


def test_check_column_differences_are_what_the_table_says():
    """With the estimate the 4-deg column is a check: the table's model value
    is the model's own zero-gap output, and its difference is model minus the
    printed average."""
    _, _, _, y = _at_x0(ESTIMATE)
    rows = table1_check(load_problem(ESTIMATE))
    assert {r["role"] for r in rows} == {"calibration", "check"}
    for r in rows:
        printed = PRINTED[(r["incidence_deg"], r["strapon"])][r["coefficient"]]
        assert r["test"] == pytest.approx(printed, abs=5.1e-4)
        assert r["difference"] == pytest.approx(r["model"] - r["test"], abs=1e-15)
        if r["role"] == "calibration":
            assert abs(r["difference"]) < 1e-14
        else:  # the 4-deg model value is what the 4-deg run starts from
            assert r["model"] == pytest.approx(
                y[names.output(r["strapon"], r["coefficient"])], abs=1e-12)
            sign = 1.0 if r["strapon"] == "windward" else -1.0
            assert r["beta_deg"] == pytest.approx(sign * 4.0, abs=1e-12)


@pytest.mark.parametrize("path", [PAPER, TWO_COLUMN], ids=["paper", "two_column"])
def test_two_column_slopes_are_through_both_columns(path):
    """The inferred reading: slopes through both columns (printed averages)."""
    problem = load_problem(path)
    model = build_model(problem)
    v = dict(zip(model.params.names, model.params.values, strict=True))
    span = math.radians(4.0 - 1.2)
    assert v["strapons.windward.aero.free_body.C_S.slope"] == pytest.approx(
        (0.222 - 0.242) / span, rel=2e-2)
    assert v["strapons.windward.aero.free_body.C_YM.slope"] == pytest.approx(
        (0.772 - 0.400) / span, rel=2e-2)
    assert v["strapons.leeward.aero.free_body.C_YM.slope"] == pytest.approx(
        (0.447 - 0.365) / -span, rel=2e-2)
    assert {r["role"] for r in table1_check(problem)} == {"calibration", "fitted"}


def test_estimate_against_published_values():
    """Slender-body nose: C_N,alpha = 2/rad on the base area for any pointed
    nose (Munk); centre of pressure 2/3 of a cone's length and 0.466 of a
    slender tangent ogive's behind the tip (Barrowman 1967, his Table)."""
    assert nose_cp_from_tip("cone", 1.5, 0.5) == pytest.approx(1.0, rel=1e-12)
    assert nose_cp_from_tip("tangent_ogive", 40.0, 0.5) / 40.0 == pytest.approx(0.466, abs=1e-3)
    # Allen & Perkins' eta at fineness 10 reads 0.68 on their curve
    assert fineness_eta(10.0) == pytest.approx(0.68, abs=0.01)
    problem, model, p, _ = _at_x0(ESTIMATE)
    x = _far_state(model, p, "windward", 0.0)
    y = _outputs(model, x, p)
    beta = y[names.output("windward", "beta")]
    # far from the core at 4 deg: normal force 2 sin(b) cos(b) + cross-flow
    # eta C_dc A_p/A sin^2 b with A_p = 1 m x 8.5 m + cone 0.5 m x 1.5 m
    a_p = 8.5 * 1.0 + 0.5 * 1.5
    cn = 2.0 * math.sin(beta) * math.cos(beta) + 0.68 * 1.2 * a_p / 0.7854 * math.sin(beta) ** 2
    assert y[names.output("windward", "C_SF")] == pytest.approx(-cn, rel=1e-3)
    assert abs(y[names.output("windward", "C_SI")]) < 1e-15  # interference gone at 40 m


def test_mirrored_strapons_get_mirrored_loads():
    """Mirror problem: mirrored states give equal coefficients and q."""
    problem = load_problem(PROBLEMS / "verification" / "mirror.yaml")
    model = build_model(problem)
    p = model.params.nominal()
    rng = np.random.default_rng(3)
    # z -> -z: positions, velocities; quaternion (q0, -q1, -q2, q3); rates (-p, -q, r)
    sign = np.array([1, 1, -1, 1, 1, -1, 1, -1, -1, 1, -1, -1, 1], dtype=float)
    lee, wind = model.state_slice("leeward"), model.state_slice("windward")
    for _ in range(5):
        x = np.array(model.x0(p)).ravel()
        d = rng.normal(size=13) * np.r_[0.3, 0.3, 0.3, 5, 5, 5, 0.1, 0.1, 0.1, 0.1, 0.5, 0.5, 0.5]
        x[lee] += d
        x[wind] += sign * d
        y = _outputs(model, x, p)
        for q in ("beta", "q", "C_S", "C_YM", "C_A", "C_SF", "C_SI", "C_YMF", "C_YMI"):
            a, b = y[names.output("leeward", q)], y[names.output("windward", q)]
            assert a == pytest.approx(b, rel=1e-12, abs=1e-12), q
        xdot = np.array(model.f(0.0, x, p)).ravel()
        np.testing.assert_allclose(xdot[lee], sign * xdot[wind], rtol=1e-10, atol=1e-10)


def _table_problem(lo: float = -20.0, hi: float = 20.0, n: int = 41):
    """Paper problem with the free-body estimate sampled into a table."""
    problem = load_problem(PAPER)
    grid = np.linspace(lo, hi, n)
    cols = {"C_S": [], "C_YM": []}
    fb = free_body_function(problem, "windward")
    for b in np.radians(grid):
        cs, cym = (float(v) for v in fb(b))
        cols["C_S"].append(cs)
        cols["C_YM"].append(cym)
    table = (f"{{beta_deg: {list(map(float, grid))}, C_S: {cols['C_S']}, "
             f"C_YM: {cols['C_YM']}}}")
    return load_problem(PAPER, [f"strapons.windward.aero.free_body.table={table}",
                                "strapons.windward.aero.free_body.form=table"]), fb


def test_table_interpolant_derivative_matches_finite_differences():
    problem, fb = _table_problem()
    model = build_model(problem)
    p = model.params.nominal()
    x_sym = ca.SX.sym("x", int(model.x0(p).numel()))
    y = model.outputs(0.0, x_sym, p)
    i_b = model.output_table.index(names.output("windward", "beta"))
    i_s = model.output_table.index(names.output("windward", "C_SF"))
    i_m = model.output_table.index(names.output("windward", "C_YMF"))
    jac = ca.Function("j", [x_sym], [ca.jacobian(y[[i_b, i_s, i_m]], x_sym)])
    f_y = ca.Function("y", [x_sym], [y[[i_b, i_s, i_m]]])
    q2_index = model.state_slice("windward").start + 8  # any state direction will do
    for theta_deg in (-10.0, -3.0, 2.5, 7.0, 15.0, 30.0):  # 30 deg: beyond the table
        x = _far_state(model, p, "windward", math.radians(theta_deg))
        j = np.array(jac(x))
        h = 1e-6
        xp, xm = x.copy(), x.copy()
        xp[q2_index] += h
        xm[q2_index] -= h
        fd = (np.array(f_y(xp)) - np.array(f_y(xm))).ravel() / (2 * h)
        np.testing.assert_allclose(j[:, q2_index], fd, rtol=1e-6, atol=1e-8)
        b = float(f_y(x)[0])
        if abs(math.degrees(b)) < 19.0:  # inside: the spline reproduces the sampled estimate
            assert float(f_y(x)[1]) == pytest.approx(float(fb(b)[0]), abs=2e-5)


def test_large_angle_join_is_continuous_in_value_and_slope():
    """Linear fit over +-5 deg: value and slope continuous at the edges, and
    the viscous cross-flow term takes over far beyond."""
    problem = load_problem(PAPER, [
        "strapons.windward.aero.free_body.form=linear",
        "strapons.windward.aero.free_body.linear={C_S: {intercept: 0.0, slope: -2.0},"
        " C_YM: {intercept: 0.0, slope: -9.0}, fitted_range_deg: [-5.0, 5.0]}"])
    fb = free_body_function(problem, "windward")
    e, h = math.radians(5.0), 1e-7
    for k, slope in ((0, -2.0), (1, -9.0)):
        left, right = float(fb(e - h)[k]), float(fb(e + h)[k])
        assert right - left == pytest.approx(2 * h * slope, abs=1e-11)  # no jump
        assert (right - float(fb(e)[k])) / h == pytest.approx(slope, rel=1e-4)
        assert float(fb(0.3 * e)[k]) == pytest.approx(slope * 0.3 * e, rel=1e-12)
    # at 60 deg the cross-flow (eta C_dc A_p/A sin^2) dominates the side force
    cf = 0.68 * 1.2 * 9.25 / 0.7854
    assert float(fb(math.radians(60.0))[0]) < -0.6 * cf * math.sin(math.radians(60.0)) ** 2


def test_moment_reference_transfer_leaves_the_physics_unchanged():
    """Far from the core the estimate's moment about the CG must not depend on
    the station its coefficients are referred to (M_CG = M_ref + r x F)."""
    xdots = []
    for x_ref in (0.0, 2.5):
        problem = load_problem(ESTIMATE, [f"strapons.windward.aero.moment_reference_x={x_ref}"])
        model = build_model(problem)
        p = model.params.nominal()
        x = _far_state(model, p, "windward", math.radians(6.0))
        x[model.state_slice("windward").start + 11] = 0.1  # a pitch rate: damping acts too
        xdots.append(np.array(model.f(0.0, x, p)).ravel()[model.state_slice("windward")])
        cym = _outputs(model, x, p)[names.output("windward", "C_YMF")]
        xdots[-1] = (xdots[-1], cym)
    (a, cym0), (b, cym1) = xdots
    np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12)
    assert abs(cym1 - cym0) > 0.1  # the coefficient itself did change


def test_dynamic_pressure_of_a_slowing_strapon():
    """q = q_inf |V_inf - dv|^2 / V_inf^2 for a strap-on slowed by dv along x."""
    problem, model, p, _ = _at_x0(PAPER)
    env = problem.environment
    v_inf = env.mach * env.speed_of_sound
    a = math.radians(env.angle_of_attack_deg)
    x = np.array(model.x0(p)).ravel()
    for dv in (0.0, 5.0, 40.0):
        x[model.state_slice("windward").start + 3] = -dv
        y = _outputs(model, x, p)
        closed = env.dynamic_pressure * ((v_inf * math.cos(a) - dv) ** 2
                                         + (v_inf * math.sin(a)) ** 2) / v_inf**2
        assert y[names.output("windward", "q")] == pytest.approx(closed, rel=1e-13)
    # and in a run: the strap-on falls back relative to the air, its q drops
    traj = simulate(model, p, problem.simulation.model_copy(update={"t_final": 0.3,
                                                                      "n_output": 31}))
    q = traj[names.output("windward", "q")]
    assert q[-1] < q[0]


@pytest.mark.parametrize("q_model", ["own", "constant"])
def test_dynamic_pressure_model_scales_the_aero_force(q_model):
    """At a fixed incidence (the strap-on's velocity relative to the air scaled
    by k, direction kept) the aero force grows as k^2 with its own q and does
    not change with constant q. Aero only, no rotation (no damping): the
    strap-on's acceleration is F_A / m."""
    problem, model, p, _ = _at_x0(PAPER, [
        f"environment.dynamic_pressure_model={q_model}",
        "forces={springs: false, thrust: false, aero: true, gravity: false}"])
    env = problem.environment
    v_inf = env.mach * env.speed_of_sound
    a = math.radians(env.angle_of_attack_deg)
    u0 = np.array([v_inf * math.cos(a), 0.0, v_inf * math.sin(a)])  # at t = 0, S = L axes
    sl = model.state_slice("windward")
    acc, beta, q = [], [], []
    for k in (1.0, 0.8, 1.3):
        x = np.array(model.x0(p)).ravel()
        x[sl.start + 3:sl.start + 6] = (k - 1.0) * u0  # body velocity: u_S = k u0
        xdot = np.array(model.f(0.0, x, p)).ravel()[sl]
        y = _outputs(model, x, p)
        acc.append(np.linalg.norm(xdot[3:6]))
        beta.append(y[names.output("windward", "beta")])
        q.append(y[names.output("windward", "q")])
    assert beta[1] == pytest.approx(beta[0], abs=1e-14)  # the same incidence
    assert beta[2] == pytest.approx(beta[0], abs=1e-14)
    assert acc[0] > 1.0  # a real load: ~q A C_S / m
    for k, f, qk in zip((0.8, 1.3), acc[1:], q[1:], strict=True):
        expected = k**2 if q_model == "own" else 1.0
        assert f / acc[0] == pytest.approx(expected, rel=1e-12)
        assert qk / q[0] == pytest.approx(expected, rel=1e-12)
    assert q[0] == pytest.approx(env.dynamic_pressure, rel=1e-12)


def test_default_damping_is_the_slender_body_value(paper_problem):
    """C_mq = -2 C_Na,nose (x_cp / l)^2: nose CP 1.0 m behind the tip at 5.5 m."""
    model = build_model(paper_problem)
    v = dict(zip(model.params.names, model.params.values, strict=True))
    assert v["strapons.windward.aero.damping.C_mq"] == pytest.approx(-2 * 2.0 * 4.5**2, rel=1e-5)


def test_validity_warning_names_the_strapon(paper_problem):
    model = build_model(paper_problem)
    traj = simulate(model, model.params.nominal(), paper_problem.simulation)
    warnings = beta_validity_warnings(traj, {"windward": 5.0, "leeward": 180.0})
    assert len(warnings) == 1 and warnings[0].startswith("windward")
