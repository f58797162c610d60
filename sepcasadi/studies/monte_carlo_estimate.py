"""One estimate of the failure probability: plain sampling when it sees enough failures,
importance sampling otherwise.

Plain sampling's interval (Clopper-Pearson, :mod:`sepcasadi.studies.monte_carlo_stats`)
is exact but, with few failures, says little more than an upper bound; at
``PLAIN_ENOUGH`` (30) failures or more it is the estimate (``method:
plain``). Below that, when an importance-sampling estimate exists
(:mod:`sepcasadi.studies.monte_carlo_importance`), it is the estimate
(``method: importance``), with its own reliability and effective sample
size; with none, plain sampling's interval stands, marked as resting on
few failures. With ``--method subset`` subset simulation takes the place of
importance sampling (its effective failures are not defined: NaN).
"""

from __future__ import annotations

from dataclasses import dataclass

from sepcasadi.studies.monte_carlo_importance import ImportanceResult
from sepcasadi.studies.monte_carlo_stats import MonteCarloStats
from sepcasadi.studies.monte_carlo_subset import SubsetEstimate

PLAIN_ENOUGH = 30  # failures that make the plain estimate the answer


@dataclass(frozen=True)
class FailureEstimate:
    """``p_failure`` with its 95 % interval (None: no honest interval), how it was made."""

    method: str  # "plain" | "importance" | "subset"
    p: float
    ci95: tuple[float, float] | None
    reliable: bool
    reason: str
    effective_failures: float  # plain: the count of failures; importance: Kish ESS of them


def failure_estimate(stats: MonteCarloStats, importance: ImportanceResult | None,
                     subset: SubsetEstimate | None = None) -> FailureEstimate:
    """The one estimate (module docstring; subset simulation where it ran instead)."""
    k = stats.collisions
    if k < PLAIN_ENOUGH and subset is not None:
        why = (f"subset simulation ({k} plain failures < {PLAIN_ENOUGH}): "
               f"{len(subset.thresholds)} intermediate levels, {subset.evaluations} runs, "
               f"coefficient of variation {subset.cov:.2f}; {subset.reason}")
        return FailureEstimate("subset", subset.p, subset.ci95, subset.reached, why,
                               float("nan"))
    if k >= PLAIN_ENOUGH or importance is None:
        enough = k >= PLAIN_ENOUGH
        why = (f"plain sampling: {k} failures in {stats.n} samples, Clopper-Pearson interval"
               + ("" if enough else f" (fewer than {PLAIN_ENOUGH} failures: little more than "
                                    "a bound; no importance-sampling estimate)"))
        return FailureEstimate("plain", stats.p_collision, tuple(stats.p_collision_ci95),
                               enough, why, float(k))
    e = importance.estimate
    why = (f"importance sampling ({k} plain failures < {PLAIN_ENOUGH}): {e.failures} of "
           f"{e.n} proposal samples fail; {e.reason}")
    return FailureEstimate("importance", e.p, e.ci95, e.reliable, why, e.ess_failures)
