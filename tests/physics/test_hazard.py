"""The hazard metric (runtime/hazard.py) against dense-grid references and finite differences.

Cases: problems/verification/hazard_reapproach.yaml (a strap-on whose
clearance grows after spring release, then falls again as a nose-in moment
swings it back towards the core's aft end) and hazard_collision.yaml (the
same, hard enough to hit it). References are computed here with numpy from
the raw output histories of a 20x denser output grid, not by the metric.
"""

from __future__ import annotations

from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from sepcasadi import names
from sepcasadi.model.build import build_model
from sepcasadi.problem.loader import load_problem
from sepcasadi.runtime.evaluator import make_evaluator
from sepcasadi.runtime.hazard import hazard_metric
from sepcasadi.runtime.hazard_grid import GridHazardMetric, hazard_expression, hazard_function
from sepcasadi.runtime.hazard_refine import contact_before as _contact_before
from sepcasadi.runtime.hazard_refine import first_contact as _first_contact
from sepcasadi.runtime.hazard_refine import minimum as _minimum
from sepcasadi.runtime.hermite import BetweenSamples
from sepcasadi.runtime.settings import IntegratorSettings
from sepcasadi.runtime.simulate import make_integrator, output_grid, simulate

CASES = Path(__file__).resolve().parents[2] / "problems" / "verification"
S = "booster"
MOMENT = "strapons.booster.tail_off.yawing_moment"


def _run(case: str, *overrides: str):
    problem = load_problem(CASES / case, overrides)
    model = build_model(problem)
    return problem, model, simulate(model, model.params.nominal(), problem.simulation)


@pytest.fixture(scope="module")
def reapproach():
    return _run("hazard_reapproach.yaml")[2], _run("hazard_reapproach.yaml",
                                                   "simulation.n_output=2401")[2]


def _zero(t: np.ndarray, v: np.ndarray, k: int) -> float:
    """Zero of the chord through samples k-1, k."""
    return float(t[k - 1] + (t[k] - t[k - 1]) * v[k - 1] / (v[k - 1] - v[k]))


def _dense_reference(traj) -> dict:
    """Interval (events on chords of the dense samples) and the minimum of the samples."""
    t, c = traj.t, traj[names.clearance(S)]
    s, m = traj[names.output(S, "spring_stroke_left")], traj[names.output(S, "clear_margin")]
    k_rel, k_clr = int(np.argmax(s <= 0)), int(np.argmax(m > 0))
    k_min = k_rel + int(np.argmin(c[k_rel:k_clr]))
    t_clear = _zero(t, -m, k_clr)
    return {"t_release": _zero(t, s, k_rel), "t_clear": t_clear, "min": c[k_min],
            "t_min": t[k_min], "c_clear": float(np.interp(t_clear, t, c)), "k_min": k_min}


def test_reapproach_against_dense_grid(reapproach):
    coarse, dense = reapproach
    h = hazard_metric(coarse).body(S)
    ref = _dense_reference(dense)
    dt, dt_dense = coarse.t[1] - coarse.t[0], dense.t[1] - dense.t[0]
    c = dense[names.clearance(S)]
    # it is a re-approach: the minimum lies well inside the interval, below the
    # initial gap and below the clearance at release, which the springs had opened
    assert ref["t_min"] > ref["t_release"] + 0.3 and ref["min"] < c[0] < np.interp(
        ref["t_release"] + 0.1, dense.t, c)
    assert h.min_clearance_m < h.initial_clearance_m
    # a sampled minimum is above the continuous one by at most max|c''| dt^2 / 8
    # (c'' from the dense samples): the reported value lies within the dense
    # grid's bound below the dense minimum, the grid form within the coarse one above
    k = ref["k_min"]
    c2 = np.abs(np.diff(c[k - 40:k + 41], 2)).max() / dt_dense**2
    assert ref["min"] - c2 * dt_dense**2 / 8 <= h.min_clearance_m <= ref["min"] + 1e-9
    assert ref["min"] - 1e-9 <= h.grid_min_clearance_m <= ref["min"] + c2 * dt**2 / 8
    assert h.grid_min_clearance_m - h.min_clearance_m > 1e-3  # the refinement matters here
    assert abs(h.t_min_clearance_s - ref["t_min"]) <= dt_dense
    # events: O(dt^2) chord errors on the dense grid (stroke and margin are smooth)
    for key in ("t_release", "t_clear"):
        assert getattr(h, f"{key}_s") == pytest.approx(ref[key], abs=1e-6)
    # c(t_clear) against the dense chord, off by at most max|c''| dt_dense^2 / 8
    # there (the nose passing the nozzle rim at ~20 m/s: |c''| ~ 1e3 m/s^2)
    j = int(np.searchsorted(dense.t, ref["t_clear"]))
    c2 = np.abs(np.diff(c[j - 25:j + 25], 2)).max() / dt_dense**2
    assert abs(h.clearance_at_clear_m - ref["c_clear"]) <= c2 * dt_dense**2 / 8 + 1e-9
    assert h.t_first_contact_s is None and not h.collision
    assert h.parts == ("shoulder", "base corner")


def test_collision_first_contact_against_fine_search():
    _, _, coarse = _run("hazard_collision.yaml")
    _, _, fine = _run("hazard_collision.yaml", "simulation.n_output=12001")
    c = fine[names.clearance(S)]
    k = int(np.argmax(c <= 0))  # first fine sample in contact
    assert 0 < k and c[k - 1] > 0
    metric = hazard_metric(coarse)
    b = metric.body(S)
    assert metric.collision and b.collision and metric.t_first_contact_s == b.t_first_contact_s
    assert fine.t[k - 1] <= b.t_first_contact_s <= fine.t[k]
    assert b.min_clearance_m < 0


def test_summary_has_exactly_the_contract_keys(reapproach):
    summary = hazard_metric(reapproach[0]).as_summary()
    assert set(summary) == {"collision", "verdict", "reason", "min_clearance_m",
                            "t_first_contact_s", "t_first_failure_s", "contacts", "bodies",
                            "definitions"}
    assert set(summary["bodies"][S]) == {
        "collision", "verdict", "reason", "min_clearance_m", "t_min_clearance_s", "parts",
        "clearance_at_clear_m", "initial_clearance_m", "t_release_s", "t_clear_s",
        "t_first_contact_s", "contacts"}
    for c in summary["contacts"]:
        assert set(c) == {"body", "partner", "t_s", "feature", "partner_feature", "depth_m",
                          "class", "failure", "outside_aero_validity", "max_abs_beta_deg"}


def test_not_clear_by_t_final_warns():
    _, _, traj = _run("hazard_reapproach.yaml", "simulation.t_final=0.5",
                      "simulation.n_output=51")
    metric = hazard_metric(traj)
    b = metric.body(S)
    assert b.t_clear_s is None and any("not clear" in w for w in metric.warnings)
    c = traj[names.clearance(S)]
    assert b.clearance_at_clear_m == c[-1]
    inside = traj.t > b.t_release_s
    assert b.min_clearance_m <= c[inside].min()


def test_function_on_synthetic_histories():
    """Hand-made histories: ends interpolated, interior samples, masking."""
    t = np.linspace(0.0, 1.0, 11)
    s = 0.25 - t  # stroke ends at 0.25
    m = t - 0.75  # clear at 0.75
    c = 1.0 - np.sin(np.pi * t)  # minimum 0 at 0.5, inside
    out = hazard_function(11)(t, c, s, m)
    assert float(out[2]) == pytest.approx(0.25) and float(out[4]) == pytest.approx(0.75)
    assert float(out[0]) == pytest.approx(0.0, abs=1e-12)
    c_end = 0.2 + t  # increasing: the minimum is the release end, interpolated
    out = hazard_function(11)(t, c_end, s, m)
    assert float(out[0]) == pytest.approx(0.45, abs=1e-12)
    assert float(out[1]) == pytest.approx(0.95, abs=1e-12)  # clearance at clear


def _metric_and_gradient(model, sim, pname: str):
    grid = output_grid(sim)
    integ = make_integrator(model, sim, grid)
    th = ca.MX.sym("th")
    p = ca.MX(ca.DM(model.params.nominal()))
    p[model.params.index(pname)] = th
    x0 = model.x0(p)
    X = ca.horzcat(x0, integ(x0=x0, p=p)["xf"])
    Y = model.outputs.map(len(grid))(ca.DM(grid).T, X, p)
    c_min = hazard_expression(model, Y, grid, S)["min_clearance"]
    return ca.Function("g", [th], [c_min, ca.jacobian(c_min, th)])


@pytest.mark.parametrize("values", [(-6100.0, -6400.0), (-10200.0, -10800.0)],
                         ids=["release-end-to-interior", "station-switch"])
def test_gradient_against_finite_differences_across_a_switch(values):
    problem, model, _ = _run("hazard_reapproach.yaml")
    g = _metric_and_gradient(model, problem.simulation, MOMENT)
    parts, t_min = [], []
    for v in values:
        value, grad = (float(x) for x in g(v))
        step = 0.5
        fd = (float(g(v + step)[0]) - float(g(v - step)[0])) / (2 * step)
        assert grad == pytest.approx(fd, rel=1e-4, abs=1e-10)
        p = model.params.with_values(model.params.nominal(), {MOMENT: v})
        h = hazard_metric(simulate(model, p, problem.simulation)).body(S)
        assert value == pytest.approx(h.grid_min_clearance_m, abs=1e-12)
        parts.append(h.parts)
        t_min.append(h.t_min_clearance_s)
    # a switch lies between the two values: of the active station (parts) or
    # from the release end to an interior sample
    assert parts[0] != parts[1] or abs(t_min[0] - t_min[1]) > 0.1
    # and the metric is continuous across it: no chord between neighbouring
    # values is much steeper than the gradients at its ends (a jump would be)
    vs = np.linspace(values[0], values[1], 7)
    vals, grads = zip(*[(float(a), float(b)) for a, b in (g(v) for v in vs)], strict=True)
    for i in range(6):
        chord = (vals[i + 1] - vals[i]) / (vs[i + 1] - vs[i])
        assert abs(chord) <= 1.5 * max(abs(grads[i]), abs(grads[i + 1]))


def test_gradient_with_the_min_at_the_moving_release_end():
    """No nose-in moment: the minimum is c(t_release), which moves with the stiffness."""
    problem, model, traj = _run("hazard_reapproach.yaml", f"{MOMENT}=-3000.0")
    h = hazard_metric(traj).body(S)
    assert h.t_min_clearance_s == h.t_release_s
    name = "strapons.booster.springs.0.stiffness"
    g = _metric_and_gradient(model, problem.simulation, name)
    k0 = model.params.nominal()[model.params.index(name)]
    grad = float(g(k0)[1])
    step = 1e-4 * k0
    fd = (float(g(k0 + step)[0]) - float(g(k0 - step)[0])) / (2 * step)
    assert grad == pytest.approx(fd, rel=1e-4) and grad > 0
    # against the true sensitivity (dense-grid reference, c on the chord at the
    # dense release time): a fixed-column end value would miss c' dt_release/dk
    def reference(k: float) -> float:
        _, _, dense = _run("hazard_reapproach.yaml", f"{MOMENT}=-3000.0", f"{name}={k}",
                           "simulation.n_output=4801")
        ref = _dense_reference(dense)
        return float(np.interp(ref["t_release"], dense.t, dense[names.clearance(S)]))

    big = 0.02 * k0
    true = (reference(k0 + big) - reference(k0 - big)) / (2 * big)
    assert grad == pytest.approx(true, rel=0.02)


def test_plume_keep_out_is_reported_not_a_collision():
    _, model, traj = _run("hazard_reapproach.yaml",
                          "analysis.plume={half_angle_deg: 20.0, length: 6.0}")
    key = names.output(S, "clearance_plume")
    assert key in model.output_table.names
    b = hazard_metric(traj).body(S)
    plume = traj[key]
    assert plume[0] > 0 > b.min_plume_clearance_m  # it falls into the cone behind the core
    assert b.min_plume_clearance_m == plume[traj.t >= b.t_release_s].min()
    assert not b.collision
    _, plain, _ = _run("hazard_reapproach.yaml")
    assert key not in plain.output_table.names


@pytest.mark.parametrize(("moment", "name", "step"), [
    (-3000.0, "strapons.booster.springs.0.stiffness", 20.0),
    (-8000.0, MOMENT, 0.5)], ids=["release-end", "inside"])
def test_grid_metric_through_the_evaluator(moment, name, step):
    """GridHazardMetric in Evaluator.metric_gradient: value as the trajectory's, AD = FD."""
    problem, model, traj = _run("hazard_reapproach.yaml", f"{MOMENT}={moment}")
    sim = problem.simulation
    ev = make_evaluator(model, output_grid(sim), [name], IntegratorSettings.of(sim))
    metric = GridHazardMetric.of(model)
    x0 = model.params.nominal()[model.params.index(name)]
    active, grad = ev.metric_gradient(metric, np.array([x0]))
    h = hazard_metric(traj).body(S)
    assert active.value == pytest.approx(h.grid_min_clearance_m, abs=1e-9)
    if moment > -5000:  # the release end, off the grid: an entry Function of the histories
        assert active.t == pytest.approx(h.t_release_s, abs=1e-4)
        assert metric.entry_function(active, output_grid(sim)) is not None
    else:
        assert active.t > h.t_release_s + 0.3
    fd = (ev.metric_gradient(metric, np.array([x0 + step]))[0].value
          - ev.metric_gradient(metric, np.array([x0 - step]))[0].value) / (2 * step)
    assert float(grad[0]) == pytest.approx(fd, rel=1e-4) and abs(grad[0] * x0) > 1e-6


def test_contact_in_a_dip_between_coarse_samples_is_found():
    """A brief contact that every sample of a coarse grid misses is still found.

    The re-approach case with a slightly stronger nose-in moment dips ~16 mm
    into the core for ~30 ms; on a 50 ms output grid every sample after
    release is clear, so only the refinement between samples can see it. The
    reference is the chord zero and the minimum of a 0.5 ms grid's samples.
    """
    moment = f"{MOMENT}=-8500.0"
    coarse = _run("hazard_reapproach.yaml", moment, "simulation.n_output=25")[2]
    dense = _run("hazard_reapproach.yaml", moment, "simulation.n_output=2401")[2]
    c_coarse = coarse[names.clearance(S)]
    assert np.all(c_coarse[1:] > 0), "precondition: the coarse samples must miss the contact"
    t, c = dense.t, dense[names.clearance(S)]
    k = int(np.argmax(c <= 0))
    assert k > 0
    h = hazard_metric(coarse).body(S)
    assert h.collision
    assert h.t_first_contact_s == pytest.approx(_zero(t, c, k), abs=1e-5)
    assert h.min_clearance_m == pytest.approx(float(c.min()), abs=1e-5)


class _Analytic(BetweenSamples):
    """A clearance given in closed form between samples (row 0), for the refinement alone."""

    def __init__(self, fun) -> None:
        self.fun = fun

    def at(self, t: float) -> np.ndarray:
        return np.array([float(self.fun(t))])


def test_negative_minimum_at_the_interval_end_gets_its_contact():
    """A dip below zero next to t_release that is no local minimum of the whole grid.

    The samples either side of the narrow dip (0.3 mm deep parabola plus a
    4 mm Gaussian) are on the parabola's falling side, so the dip-contact
    search skips it, but the interval's minimum finds it below zero: the
    contact must then be the zero before that minimum (reference: the first
    sign change of a 1 us numpy grid of the same function).
    """
    def c_of(t):
        t = np.asarray(t, dtype=float)
        return 0.0003 + 5 * (t - 0.095) ** 2 - 0.004 * np.exp(-(((t - 0.1075) / 0.0012) ** 2))

    t = np.round(np.arange(0, 0.3001, 0.005), 10)
    c, bs = c_of(t), _Analytic(c_of)
    c_min, t_min = _minimum(t, c, bs, 0, 0.101, 0.25)
    assert c_min < 0
    assert _first_contact(t, c, bs, 0) is None  # precondition: the dip search misses it
    fine = np.arange(0.101, 0.25, 1e-6)
    k = int(np.argmax(c_of(fine) <= 0))
    assert _contact_before(t, bs, 0, t_min) == pytest.approx(fine[k], abs=2e-6)
