"""The critical-slope study: the slope it sets is the slope the model has; the
metric; the paper's adverse directions; the sweep's crossing."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sepcasadi import names
from sepcasadi.model.aero.directions import compare_directions, paper_adverse_directions
from sepcasadi.model.build import build_model
from sepcasadi.runtime.simulate import simulate
from sepcasadi.studies.critical_slope import (
    CriticalSlopeOptions,
    clearance_metric,
    run_critical_slope,
    with_slope,
)
from tests.conftest import PROBLEMS
from tests.helpers import pitch_quaternion

PAPER = PROBLEMS / "paper_4deg_estimate.yaml"  # the estimate reading


def _free_body_slope(model, p, strapon: str, part: str) -> float:
    """d(part)/d(beta) at beta = 0 far from the core, by central differences in theta."""
    i_b = model.output_table.index(names.output(strapon, "beta"))
    i_c = model.output_table.index(names.output(strapon, part))
    sl = model.state_slice(strapon)
    sign = 1.0 if strapon == "windward" else -1.0
    values = []
    for theta in (-1e-6, 1e-6):
        x = np.array(model.x0(p)).ravel()
        x[sl.start + 2] += sign * 40.0
        # pitch so that beta is +-1e-6 about zero (the cross-flow term adds ~1e-5 rel.)
        # beta = alpha + theta on either side
        x[sl.start + 6:sl.start + 10] = pitch_quaternion(-math.radians(4.0) + theta)
        y = np.array(model.outputs(0.0, x, p)).ravel()
        values.append((y[i_b], y[i_c]))
    (b0, c0), (b1, c1) = values
    return (c1 - c0) / (b1 - b0)


@pytest.mark.parametrize(("coefficient", "part", "slope"),
                         [("C_YM", "C_YMF", -3.3), ("C_S", "C_SF", -1.1), ("C_S", "C_SF", 0.7)])
def test_with_slope_sets_the_model_slope(estimate_problem, coefficient, part, slope):
    model = build_model(estimate_problem)
    p0 = model.params.nominal()
    other = "C_SF" if part == "C_YMF" else "C_YMF"
    p = with_slope(model, p0, estimate_problem, coefficient, slope)
    for s in model.strapon_names:
        assert _free_body_slope(model, p, s, part) == pytest.approx(slope, rel=1e-4)
        # the other coefficient's slope is left as it was
        assert _free_body_slope(model, p, s, other) == pytest.approx(
            _free_body_slope(model, p0, s, other), rel=1e-4, abs=1e-6)


def test_metric_is_the_clearance_after_release(estimate_problem):
    model = build_model(estimate_problem)
    traj = simulate(model, model.params.nominal(), estimate_problem.simulation)
    metric = clearance_metric(traj)
    c = traj[names.clearance("windward")]
    # the windward collision is after release, before it is clear; the hazard metric refines
    # the grid minimum between output times, so it is at or below it
    assert metric <= c.min() + 1e-9 and metric == pytest.approx(c.min(), abs=0.02)
    assert metric < traj[names.clearance("windward")][0]  # not the t = 0 gap


def test_paper_directions_follow_its_example(estimate_problem):
    """Paper: leeward free-body side force favourable (reduced), windward adverse
    (increased)."""
    model = build_model(estimate_problem)
    d = paper_adverse_directions(model, model.params.nominal())
    assert d["strapons.leeward.aero.multipliers.C_SF"]["direction"] == -1
    assert d["strapons.windward.aero.multipliers.C_SF"]["direction"] == 1
    assert d["strapons.windward.aero.multipliers.C_A"]["direction"] == 0
    rows = compare_directions(d, {"strapons.windward.aero.multipliers.C_SF": -0.5,
                                  "strapons.leeward.aero.multipliers.C_SF": -0.1})
    agree = {r["multiplier"]: r["agree"] for r in rows}
    assert agree["strapons.windward.aero.multipliers.C_SF"] is True
    assert agree["strapons.leeward.aero.multipliers.C_SF"] is False
    assert agree["strapons.windward.aero.multipliers.C_A"] is None


def test_critical_slope_separates_collision_from_clearance(estimate_problem):
    """At the critical slope +- 2 tolerances the verdict flips (nominal case)."""
    opts = CriticalSlopeOptions(n_sweep=5, tolerance=0.05, yawing_moment_range=(-12.0, 4.0),
                                side_force_range=(-4.0, 2.0))
    result = run_critical_slope(estimate_problem, opts)
    crit = result.sweeps["C_YM"].critical["nominal"]
    assert crit is not None
    model = build_model(estimate_problem)
    p0 = model.params.nominal()
    below = simulate(model, with_slope(model, p0, estimate_problem, "C_YM", crit - 0.1),
                     estimate_problem.simulation)
    above = simulate(model, with_slope(model, p0, estimate_problem, "C_YM", crit + 0.1),
                     estimate_problem.simulation)
    assert clearance_metric(below) < 0.0 < clearance_metric(above)
