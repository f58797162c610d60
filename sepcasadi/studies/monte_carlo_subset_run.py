"""Subset simulation of a Monte Carlo problem: the limit state of a batch of standard
normal points is the one verdict of their runs.

``g(z)`` is the smallest hazard minimum clearance over the strap-ons minus
``dispersions.requirement_m`` where the verdict says the sample does not
fail, and at most ``-1e-9`` m where it fails (a failure-class contact, or a
failed integration), so ``g <= 0`` is exactly the verdict's failure. Runs
on this process, with the plain run's evaluator.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from sepcasadi.studies.monte_carlo_eval import ChunkResult, SampleEvaluator
from sepcasadi.studies.monte_carlo_mixture import values_of_z
from sepcasadi.studies.monte_carlo_subset import SubsetEstimate, subset_simulation
from sepcasadi.studies.monte_carlo_verdict import ChunkVerdict

VerdictOf = Callable[[SampleEvaluator, ChunkResult], ChunkVerdict]
TINY = 1e-9  # [m]


def verdict_limit_state(ev: SampleEvaluator, verdict_of: VerdictOf, chunk: int = 256
                        ) -> Callable[[np.ndarray], np.ndarray]:
    """``g(z)`` of rows ``z`` over the random entries (module docstring) [m]."""
    req = ev.requirement_m

    def g(z: np.ndarray) -> np.ndarray:
        out = np.empty(len(z))
        for a in range(0, len(z), chunk):
            b = min(a + chunk, len(z))
            res = ev.evaluate(np.arange(a, b), values_of_z(ev.plan, z[a:b]))
            fails = verdict_of(ev, res).fails
            with np.errstate(invalid="ignore"):
                c = np.nanmin(np.where(np.isfinite(res.clearance), res.clearance, np.inf),
                              axis=1) - req
            out[a:b] = np.where(fails, np.minimum(c, -TINY), np.maximum(c, TINY))
        return out

    return g


def run_subset(ev: SampleEvaluator, seed: int, n_level: int, verdict_of: VerdictOf
               ) -> SubsetEstimate:
    """Subset simulation with ``n_level`` samples per level (``seed`` its generator)."""
    k = int(ev.plan.random_entries.sum())
    return subset_simulation(verdict_limit_state(ev, verdict_of), k, n=n_level, seed=seed)
