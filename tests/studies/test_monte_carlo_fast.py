"""The rk4 Monte Carlo backend against the accurate path (simulate + hazard_metric).

The expected values come from the accurate path (CVODES at the problem's
1e-10 and the golden-section/regula-falsi refinement of runtime.hazard), an
implementation independent of the RK4 grid and the vectorised refinement.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from sepcasadi.problem.loader import load_problem
from sepcasadi.runtime.batch_rk import rk_grid
from sepcasadi.runtime.compiler import find_compiler
from sepcasadi.runtime.hazard import HazardEvaluator, hazard_metric
from sepcasadi.runtime.simulate import make_integrator, simulate
from sepcasadi.studies.monte_carlo_check import TOLERANCE_M, reference_simulation
from sepcasadi.studies.monte_carlo_eval import sample_evaluator
from sepcasadi.studies.monte_carlo_fast import FastGrid, fast_runner
from tests.conftest import PROBLEMS

# the estimate reading: its samples contact the core, so contact times and deep
# minima are there to compare (the inferred reading's minima sit at release)
PAPER = PROBLEMS / "paper_4deg_estimate.yaml"
N = 12
AFT_EDGE = {"aft frustum", "aft rim", "base corner"}


def test_rk_grid_has_the_band_ends_and_no_step_longer_than_asked():
    g = rk_grid(1.5, 0.01, ((0.07, 0.0005),))
    steps = np.diff(g)
    assert g[0] == 0.0 and g[-1] == pytest.approx(1.5)
    assert np.any(np.isclose(g, 0.07, atol=1e-15))
    assert steps[g[:-1] < 0.07 - 1e-12].max() <= 0.0005 + 1e-15
    assert steps.max() <= 0.01 + 1e-15 and steps.min() > 0


@pytest.fixture(scope="module")
def runs():
    if find_compiler() is None:
        pytest.skip("no C compiler")
    problem = load_problem(PAPER)
    ev = sample_evaluator(problem, "test", "rk4")
    values = ev.plan.samples(problem.dispersions.seed, 0, N)
    P = np.tile(ev.model.params.nominal(), (N, 1))
    P[:, list(ev.plan.indices)] = values
    sim = problem.simulation
    integ, hz = make_integrator(ev.model, sim), HazardEvaluator.of(ev.model, sim.n_output)
    ref = [hazard_metric(simulate(ev.model, p, sim, integ), hz) for p in P]
    return ev, P, ev.runner.chunk(P), ref


def _ref(ref, key):
    return np.array([[np.nan if getattr(b, key) is None else getattr(b, key) for b in h.bodies]
                     for h in ref])


@pytest.mark.slow
def test_clearance_within_tolerance_of_the_accurate_path(runs):
    _, _, got, ref = runs
    want = _ref(ref, "min_clearance_m")
    clear = want > 0  # see test_deep_penetration_is_a_collision_either_way
    assert clear.any()
    assert np.abs(got.clearance - want)[clear].max() <= TOLERANCE_M


@pytest.mark.slow
def test_deep_penetration_is_a_collision_either_way(runs):
    _, _, got, ref = runs
    want = _ref(ref, "min_clearance_m")
    # Deep below zero the accurate path's golden section is not unimodal-safe
    # (measured: up to 3.4 mm apart over 60 samples); the flag is what counts.
    deep = want <= 0
    assert np.all(got.clearance[deep] <= 0)
    np.testing.assert_array_equal(got.collision, np.array([[b.collision for b in h.bodies]
                                                           for h in ref]))


@pytest.mark.slow
def test_event_times_and_parts_match_the_accurate_path(runs):
    _, _, got, ref = runs
    for key, mine in (("t_release_s", got.t_release), ("t_clear_s", got.t_clear)):
        want = _ref(ref, key)
        np.testing.assert_array_equal(np.isnan(mine), np.isnan(want))
        assert np.nanmax(np.abs(mine - want)) < 1e-4, key
    want = _ref(ref, "t_first_contact_s")
    np.testing.assert_array_equal(np.isnan(got.t_contact), np.isnan(want))
    assert not np.isnan(want).all()  # contacts to compare
    # a clearance difference dc moves a contact by dc / |c'|: the clearances agree to
    # ~0.1 mm, 0.2 mm at ~1 m/s is 2e-4 s (measured: 1.0e-5 s on these 12 samples)
    assert np.nanmax(np.abs(got.t_contact - want)) < 2e-4
    want = _ref(ref, "min_clearance_m")
    parts = [tuple("/".join(b.parts) for b in h.bodies) for h in ref]
    for r in range(N):
        for j in range(want.shape[1]):
            if want[r, j] > 0:
                mine, theirs = got.parts[r][j].split("/"), parts[r][j].split("/")
                assert mine[0] == theirs[0]
                # a minimum on the core's aft edge: frustum and rim meet there, the
                # two paths may name either (measured: 6 of 300 clear strap-ons)
                assert mine[1] == theirs[1] or {mine[1], theirs[1]} <= AFT_EDGE


@pytest.mark.slow
def test_a_sample_is_the_same_in_any_chunk(runs):
    ev, P, whole, _ = runs
    a, b = ev.runner.chunk(P[:5]), ev.runner.chunk(P[5:])
    np.testing.assert_array_equal(np.vstack([a.clearance, b.clearance]), whole.clearance)
    np.testing.assert_array_equal(np.vstack([a.t_contact, b.t_contact]), whole.t_contact)
    assert a.parts + b.parts == whole.parts


@pytest.mark.slow
def test_threads_give_the_same_numbers(runs):
    ev, P, whole, _ = runs
    two = fast_runner(ev.model, ev.problem.simulation, threads=2).chunk(P)
    np.testing.assert_array_equal(two.clearance, whole.clearance)
    np.testing.assert_array_equal(two.t_contact, whole.t_contact)


@pytest.mark.slow
def test_samples_outside_the_release_window_are_rerun_on_the_cvodes_path(runs):
    ev, _, _, _ = runs
    values = ev.plan.samples(ev.problem.dispersions.seed, 0, 3)
    narrow = fast_runner(ev.model, ev.problem.simulation, FastGrid(release_window=(0.0, 0.0)))
    got = replace(ev, runner=narrow).evaluate(np.arange(3), values)
    want = replace(ev, runner=ev.fallback).evaluate(np.arange(3), values)
    np.testing.assert_array_equal(got.clearance, want.clearance)
    assert got.parts == want.parts


@pytest.mark.slow
def test_the_accuracy_checks_finer_reference_settles_a_deep_minimum(runs):
    """Sample 31 of the paper's seed: on the 5 ms grid the accurate path's golden
    section finds a local minimum 3.4 mm above the one the 1 ms grid (and the
    0.25 ms grid, to 1e-10 m) finds; rk4 agrees with the finer grid."""
    ev, _, _, _ = runs
    values = ev.plan.samples(ev.problem.dispersions.seed, 31, 32)
    p = ev.model.params.nominal()
    p[list(ev.plan.indices)] = values[0]
    coarse = hazard_metric(simulate(ev.model, p, ev.problem.simulation)).bodies[1]
    sim = reference_simulation(ev.problem.simulation)
    fine = hazard_metric(simulate(ev.model, p, sim)).bodies[1]
    assert coarse.min_clearance_m - fine.min_clearance_m > 2e-3  # the 5 ms grid's miss
    got = ev.runner.chunk(p[None, :])
    assert abs(got.clearance[0, 1] - fine.min_clearance_m) < TOLERANCE_M
