"""Rare failures on the paper vehicle: importance sampling against plain sampling where
both measure (p about 1e-2, problems/verification/mc_rare_weak_springs.yaml), and the
designed springs, where plain sampling sees nothing and the estimate must still be
positive, with a finite interval and a verified design point."""

from __future__ import annotations

import json

import pytest

from sepcasadi.problem.loader import load_problem
from sepcasadi.studies.monte_carlo import MonteCarloOptions, run_monte_carlo
from tests.conftest import PROBLEMS

WEAK = PROBLEMS / "verification" / "mc_rare_weak_springs.yaml"
PAPER = PROBLEMS / "paper_4deg.yaml"
DESIGN = PROBLEMS.parent / "results" / "paper_4deg" / "design" / "summary.json"


@pytest.mark.slow
def test_importance_sampling_agrees_with_plain_sampling_near_1e_2():
    """4,000 plain samples (about 40 failures) and 2,000 importance samples: the two 95 %
    intervals overlap, the IS one rests on >= 30 effective failures, and its design point
    lies on the limit state of the exact metric."""
    res = run_monte_carlo(load_problem(WEAK), MonteCarloOptions(n=4000, check=0,
                                                                importance=2000))
    lo, hi = res.stats.p_collision_ci95
    assert res.stats.collisions >= 15  # plain sampling measures it
    imp = res.importance.estimate
    assert imp.reliable, imp.reason
    assert imp.ci95[0] < hi and lo < imp.ci95[1]
    assert imp.ci95[1] - imp.ci95[0] < hi - lo  # and IS is the tighter of the two
    wind = next(m for m in res.importance.form.modes if m.mode.name == "core:windward")
    assert wind.verified and abs(wind.g_exact_m) <= 1e-3 and 1.5 < wind.beta < 3.5


@pytest.mark.slow
def test_designed_springs_have_a_positive_probability_with_an_honest_interval():
    """The designed springs: no plain failure in 200 samples; the estimate is by importance
    sampling, positive, with lower < upper, its ESS reported, and a FORM design point with
    beta < 10 on the limit state."""
    design = json.loads(DESIGN.read_text())["design"]
    problem = load_problem(PAPER, [f"{k}={v!r}" for k, v in design.items()])
    res = run_monte_carlo(problem, MonteCarloOptions(n=200, check=0, importance=1000))
    assert res.stats.collisions == 0
    est = res.estimate
    assert est.method == "importance" and est.p > 0
    assert est.ci95 is not None and est.ci95[0] < est.ci95[1]
    assert est.effective_failures > 0
    points = res.importance.form.design_points
    assert points and points[0].verified and points[0].beta < 10
