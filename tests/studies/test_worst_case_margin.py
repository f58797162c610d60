"""The worst case on the hazard metric: its entries (AD against differences) and the
robustness margin by continuation (known boundaries, a nominal collision)."""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest

from sepcasadi.runtime.evaluator import make_evaluator
from sepcasadi.runtime.settings import IntegratorSettings
from sepcasadi.runtime.simulate import output_grid
from sepcasadi.solvers.box import UncertainBox, uncertainty_box
from sepcasadi.solvers.continuation import Probe, continuation_margin
from sepcasadi.solvers.formulation import build_worst_case_nlp
from sepcasadi.solvers.hazard_entries import hazard_family
from sepcasadi.solvers.margin import MarginStep
from sepcasadi.studies.worst_case import WorstCaseOptions
from sepcasadi.studies.worst_case_margin import MarginProber
from tests.helpers import toy_family


@pytest.fixture(scope="module")
def paper_model(paper_problem):
    from sepcasadi.model.build import build_model

    return build_model(paper_problem)



def _continuation_probe(w, dw, calls):
    """``s -> Probe`` of the worst case ``w(s)`` with its slope, recording each s."""
    def probe(s):
        calls.append(s)
        return Probe(MarginStep(s, w(s), np.array([s]), w(s) <= 0.0, True), dw(s))
    return probe


def test_margin_continuation_finds_a_known_boundary_in_few_probes():
    # worst case of c = 0.3 - 0.4 d1 - 0.2 d2 - 0.5 d1 d2 over |d_i| <= s (all at the vertex
    # d = (s, s)): W(s) = 0.3 - 0.6 s - 0.5 s^2, zero at s* = (-0.6 + sqrt(0.96)) / 1.0
    calls = []
    probe = _continuation_probe(lambda s: 0.3 - 0.6 * s - 0.5 * s * s, lambda s: -0.6 - s,
                                calls)
    root = -0.6 + math.sqrt(0.36 + 0.6)
    res = continuation_margin(probe, 0.3, 0.25, 3.0, 1e-4)
    assert res.bounded and not res.nominal_collides
    assert res.margin <= root <= res.s_collision and res.s_collision - res.margin <= 1e-4
    # Newton steps on the envelope slope: far fewer probes than bisecting [0, 3] to 1e-4 (15)
    assert len(calls) <= 6
    assert res.as_dict(("p",))["at_margin"]["parameters"] == {"p": res.margin}


def test_margin_none_when_the_nominal_case_collides_and_unbounded_when_nothing_does():
    calls = []
    res = continuation_margin(_continuation_probe(lambda s: -0.1 - s, lambda s: -1.0, calls),
                              -0.1, 0.25)
    assert res.margin is None and res.nominal_collides and res.s_collision == 0.0
    assert not calls  # nothing to search: no box around a colliding nominal is free
    assert "nominal case collides" in res.as_dict(("p",))["note"]
    res = continuation_margin(_continuation_probe(lambda s: 1.0, lambda s: 0.0, calls), 1.0,
                              0.25, 3.0)
    assert not res.bounded and res.margin == 3.0


def test_hazard_entries_gradient_matches_central_differences(paper_problem, paper_model):
    box = uncertainty_box(paper_problem, paper_model)
    tight = IntegratorSettings(rtol=1e-12, atol=1e-12, method="bdf", iteration="newton")
    ev = make_evaluator(paper_model, output_grid(paper_problem.simulation), box.names, tight)
    family = hazard_family(ev)
    theta = np.array([1.1, 0.9, 1.2, 0.8, 1.05, 1.15, 0.85, 1.2, 0.95, 0.9])
    values = family.evaluate(theta)
    n = len(ev.grid)
    # entries: the leeward release end (interpolated between samples: its time moves with
    # theta), a windward sample inside its interval, and the windward clear end
    picks = [0, n + 2 + 1 + 100, 2 * (n + 2) - 1]
    th, q = ca.MX.sym("th", len(box)), ca.MX.sym("q", family.q_table.shape[1])
    grad = ca.Function("g", [th, q], [ca.gradient(family.objective(th, q), th)])
    # h: the integrator's noise (rtol 1e-12) stays below 1e-7 of the slopes, and the
    # truncation error of the clear end (an interpolated event: large curvature) below 1e-4
    h = 2e-4
    for e in picks:
        qe = family.q_table[e]
        # (a sample through the point Function, integrated only to its time: its own steps)
        assert float(family.objective(theta, qe)) == pytest.approx(values[e], abs=1e-7)
        g_ad = np.array(grad(theta, qe)).ravel()
        g_fd = np.array([(float(family.objective(theta + h * d, qe))
                          - float(family.objective(theta - h * d, qe))) / (2 * h)
                         for d in np.eye(len(box))])
        assert np.abs(g_ad - g_fd).max() <= 1e-4 * max(np.abs(g_fd).max(), 1e-3), \
            family.labels[e]


def test_margin_by_continuation_through_the_nlp_on_a_known_boundary():
    # c = 0.3 - 0.4 d1 - 0.2 d2 - 0.5 d1 d2, d = multiplier - 1, plus a second entry that
    # never matters; bilinear: worst at the vertex d = (s, s), W(s) = 0.3 - 0.6 s - 0.5 s^2
    family, box = _bilinear()
    nlp = build_worst_case_nlp(family.objective, box, family.q_table[0])
    prober = MarginProber(family, nlp, box, np.array([1.0, -1.0]), WorstCaseOptions())
    root = -0.6 + math.sqrt(0.36 + 0.6)
    res = continuation_margin(prober, 0.3, 0.25, 3.0, 1e-3)
    assert res.margin <= root <= res.s_collision and res.s_collision - res.margin <= 1e-3
    np.testing.assert_allclose(res.at_collision.theta, 1.0 + res.s_collision, atol=1e-6)
    assert len(res.steps) <= 8


class _NoSolve:
    """An NLP that must not be solved."""

    def solve(self, *args, **kwargs):
        raise AssertionError("IPOPT ran although a start already collides")


def _bilinear():
    th = ca.SX.sym("th", 2)
    d = th - 1.0
    c = 0.3 - 0.4 * d[0] - 0.2 * d[1] - 0.5 * d[0] * d[1]
    family = toy_family(ca.Function("E", [th], [ca.vertcat(c, c + 1.0)]))
    box = UncertainBox(("a", "b"), np.full(2, 0.75), np.full(2, 1.25), np.ones(2),
                       ("aero", "aero"))
    return family, box


def test_a_colliding_start_proves_the_probe_without_a_search():
    """W(s) = 0.3 - 0.6 s - 0.5 s^2 at the vertex (1 + s, 1 + s): at s = 1 the linearised
    worst corner collides (-0.8 m), which is the probe's answer with no IPOPT run."""
    family, box = _bilinear()
    prober = MarginProber(family, _NoSolve(), box, np.array([1.0, 1.0]), WorstCaseOptions())
    probe = prober(1.0)
    assert probe.step.collision and probe.step.reason == "collision"
    assert probe.step.worst == pytest.approx(-0.8, abs=1e-12)
    np.testing.assert_allclose(probe.step.theta, [2.0, 2.0])
    assert "no search" in probe.step.note
    # envelope slope at the vertex: g . (theta - 1) / s = dW/ds = -0.6 - s
    assert probe.slope == pytest.approx(-1.6, abs=1e-9)


def test_a_free_probe_still_runs_the_search():
    """At s = 0.1 no start collides (W = 0.235 m): the search must run (and here fail)."""
    family, box = _bilinear()
    prober = MarginProber(family, _NoSolve(), box, np.array([1.0, 1.0]), WorstCaseOptions())
    with pytest.raises(AssertionError, match="IPOPT ran"):
        prober(0.1)


def test_ipopt_stops_at_its_first_iterate_below_the_threshold():
    """W(s) of the bilinear toy in the box widened to s = 1: the minimum is -0.8 m at
    (2, 2); from (1, 1) (0.3 m) IPOPT with stop_below=0 ends early below 0, not there."""
    family, box = _bilinear()
    wide = box.widened(1.0, True)
    full = build_worst_case_nlp(family.objective, wide, family.q_table[0])
    stop = build_worst_case_nlp(family.objective, wide, family.q_table[0], stop_below=0.0)
    a, b = full.solve(np.ones(2)), stop.solve(np.ones(2))
    assert a.success and a.value == pytest.approx(-0.8, abs=1e-6)
    assert b.status == "User_Requested_Stop" and not b.success
    assert -0.8 < b.value < 0.0 and b.iterations < a.iterations
    assert float(family.evaluate(b.theta).min()) == pytest.approx(b.value, abs=1e-12)
