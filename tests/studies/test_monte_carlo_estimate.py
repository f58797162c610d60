"""The one p_failure: plain sampling with 30 failures or more, else importance sampling
(or subset simulation), and never an interval the estimate does not have."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from sepcasadi.studies.monte_carlo_estimate import failure_estimate
from sepcasadi.studies.monte_carlo_weighted import weighted_estimate


def _stats(k: int, n: int = 1000):
    return SimpleNamespace(collisions=k, n=n, p_collision=k / n,
                           p_collision_ci95=(max(0.0, k / n - 0.01), k / n + 0.01))


def _imp(fails: np.ndarray, log_w: np.ndarray):
    return SimpleNamespace(estimate=weighted_estimate(fails, log_w))


def test_enough_plain_failures_make_the_plain_estimate():
    f = np.zeros(100, dtype=bool)
    f[:40] = True
    est = failure_estimate(_stats(30), _imp(f, np.full(100, -5.0)))
    assert est.method == "plain" and est.reliable and est.p == 0.03


def test_few_plain_failures_take_importance_sampling_with_its_reliability():
    f = np.zeros(2000, dtype=bool)
    f[::4] = True
    rng = np.random.default_rng(0)
    est = failure_estimate(_stats(0), _imp(f, rng.normal(-15.0, 0.3, 2000)))
    assert est.method == "importance" and est.reliable
    assert 0 < est.ci95[0] < est.p < est.ci95[1]
    assert est.effective_failures > 30


def test_degenerate_importance_sampling_is_not_reliable_and_has_no_interval():
    est = failure_estimate(_stats(0), _imp(np.zeros(50, dtype=bool), np.zeros(50)))
    assert est.method == "importance" and not est.reliable and est.ci95 is None


def test_no_rare_estimate_leaves_plain_marked_as_little_more_than_a_bound():
    est = failure_estimate(_stats(2), None)
    assert est.method == "plain" and not est.reliable and "bound" in est.reason
