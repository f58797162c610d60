"""The paper's findings, checked from the runs (nominal and 25 % adverse).

These tests run ``problems/verification/two_column.yaml`` (the inferred
reading with its linear fit ending at the test data's edge), as checks of
the study machinery. The paper file itself (``problems/paper_4deg.yaml``,
the inferred reading, linear to 12 deg) is collision-free nominal and
adverse; with the estimated free-body data
(``problems/paper_4deg_estimate.yaml``) the nominal run collides;
``results/paper_4deg/critical_slope`` has the free-body slope at which the
verdict turns.
"""

from __future__ import annotations

import numpy as np
import pytest

from sepcasadi import names
from sepcasadi.model.build import build_model
from sepcasadi.model.model import aero_multiplier_names
from sepcasadi.problem.loader import load_problem
from sepcasadi.runtime.evaluator import make_evaluator
from sepcasadi.runtime.metrics import window_metric
from sepcasadi.runtime.settings import IntegratorSettings
from sepcasadi.runtime.simulate import output_grid
from sepcasadi.studies.paper import ADVERSE, findings, run_paper_study
from tests.conftest import PROBLEMS

TWO_COLUMN = PROBLEMS / "verification" / "two_column.yaml"


@pytest.fixture(scope="module")
def study():
    return run_paper_study(load_problem(TWO_COLUMN))


def test_nominal_separation_collision_free(study):
    assert findings(study)["nominal_collision_free"]
    for name in study.nominal.model.strapon_names:
        assert study.nominal[names.clearance(name)].min() > 0.0


def test_windward_gap_builds_up_more_slowly_than_leeward(study):
    assert findings(study)["windward_slower_than_leeward_nominal"]
    window = study.window_min_clearance_m
    assert window["nominal"]["windward"] < window["nominal"]["leeward"]


def test_adverse_case_slows_windward_and_stays_collision_free(study):
    f = findings(study)
    assert f["windward_slower_under_adverse"]
    assert f["adverse_collision_free"]
    window = study.window_min_clearance_m
    assert window[ADVERSE]["windward"] < window["nominal"]["windward"]


def test_heuristic_corner_is_on_the_box(study):
    m = study.case.multipliers
    assert np.all(np.isclose(m, 0.75) | np.isclose(m, 1.25))
    # AD direction rule: raised where the derivative is negative (adverse)
    np.testing.assert_array_equal(m > 1.0, study.case.gradient < 0.0)


def test_metric_gradient_matches_central_differences():
    paper_problem = load_problem(TWO_COLUMN, ["simulation.rtol=1e-12", "simulation.atol=1e-12"])
    model = build_model(paper_problem)
    names = [n for n in aero_multiplier_names(model) if ".windward." in n]
    sim = paper_problem.simulation
    ev = make_evaluator(model, output_grid(sim), names, IntegratorSettings.of(sim))
    metric = window_metric(model, paper_problem.analysis.window, ["windward"])
    theta = np.ones(len(names))
    _, grad = ev.metric_gradient(metric, theta)
    # CVODES leaves step-selection noise in the clearance (~1e-10 m at rtol 1e-12), so a
    # small step would difference noise; the metric is near-linear, but not enough for
    # h = 1e-2: its third derivative in C_A (~0.02 m, measured with the nozzles of the
    # paper problem's surfaces) costs f3 h^2 / 6 = 3e-7 m per unit there. h = 3e-3.
    h = 3e-3
    for j in range(len(names)):
        e = np.zeros(len(names))
        e[j] = h
        fd = (ev.metric_gradient(metric, theta + e)[0].value
              - ev.metric_gradient(metric, theta - e)[0].value) / (2 * h)
        assert grad[j] == pytest.approx(fd, rel=1e-5, abs=1e-9)


def test_metric_is_the_hazard_metric(study):
    """``metric`` is the headline (hazard) metric, not the window minimum."""
    for case, h in study.hazard.items():
        for b in h.bodies:
            assert study.metric[case][b.name] == b.min_clearance_m
