"""Statistics of a Monte Carlo run: probability of re-contact and clearance quantiles.

Confidence intervals come from scipy (``binomtest(...).proportion_ci``,
Clopper-Pearson "exact"), never from a formula of ours. With no collision
the two-sided interval's upper end is reported beside the one-sided 95 %
upper bound (the "zero-failure" bound, about 3/n).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.stats import binomtest, spearmanr

from sepcasadi.studies.monte_carlo_verdict import FAILURE_CLASSES, ChunkVerdict

#: Clearance quantiles reported [-]: 1 %, the 3-sigma tail 0.135 %.
QUANTILES = (0.01, 0.00135)


@dataclass(frozen=True)
class MonteCarloStats:
    """What a separation analyst quotes from a Monte Carlo run.

    Attributes
    ----------
    n, collisions
        Samples evaluated and samples below the requirement.
    p_collision, p_collision_ci95
        Estimated probability and its two-sided 95 % Clopper-Pearson interval.
    p_collision_upper95
        One-sided 95 % upper bound (the zero-failure bound when nothing collides).
    clearance_quantiles_m
        ``{"1%": .., "0.135%": .., "min": ..}`` of the per-sample clearance [m].
    influence
        ``(parameter, Spearman rank correlation with the clearance)``, largest
        magnitude first.
    failures_by_class
        Per failure class (:data:`~sepcasadi.studies.monte_carlo_verdict.FAILURE_CLASSES`)
        the samples failing by it, with its probability and 95 % intervals; the
        counts sum to ``collisions``.
    failures_by_class_by_strapon
        Per strap-on, the same counts over its own contacts and clearance.
    pair_after_clear, pair_after_clear_by_strapon
        Samples with a pair contact after both strap-ons were clear (failure or
        not, ``analysis.pair_contact``), overall and per strap-on involved.
    """

    n: int
    collisions: int
    p_collision: float
    p_collision_ci95: tuple[float, float]
    p_collision_upper95: float
    clearance_quantiles_m: dict[str, float]
    influence: tuple[tuple[str, float], ...]
    failures_by_class: dict[str, ClassCount]
    failures_by_class_by_strapon: dict[str, dict[str, int]]
    pair_after_clear: int
    pair_after_clear_by_strapon: dict[str, int]


@dataclass(frozen=True)
class ClassCount:
    """Samples failing by one class: count, estimate, two-sided 95 % interval, upper bound."""

    count: int
    p: float
    ci95: tuple[float, float]
    upper95: float


def class_counts(failure_class: np.ndarray) -> dict[str, ClassCount]:
    """:class:`ClassCount` of each failure class among ``failure_class`` (one per sample)."""
    n = int(failure_class.size)
    out = {}
    for k in FAILURE_CLASSES:
        count = int(np.count_nonzero(failure_class == k))
        p, ci, upper = collision_probability(count, n)
        out[k] = ClassCount(count, p, ci, upper)
    return out


def collision_probability(collisions: int, n: int) -> tuple[float, tuple[float, float], float]:
    """Estimate, two-sided 95 % interval and one-sided 95 % upper bound (Clopper-Pearson)."""
    if n <= 0:
        raise ValueError("no samples")
    two = binomtest(collisions, n).proportion_ci(confidence_level=0.95, method="exact")
    one = binomtest(collisions, n, alternative="less").proportion_ci(
        confidence_level=0.95, method="exact")
    return collisions / n, (float(two.low), float(two.high)), float(one.high)


def influence_ranking(names: tuple[str, ...], values: np.ndarray,
                      clearance: np.ndarray) -> tuple[tuple[str, float], ...]:
    """Parameters ranked by |Spearman rho| between their value and the clearance."""
    ranked = []
    for j, name in enumerate(names):
        col = values[:, j]
        rho = 0.0 if np.ptp(col) == 0 or np.ptp(clearance) == 0 else float(
            spearmanr(col, clearance).statistic)
        ranked.append((name, rho))
    return tuple(sorted(ranked, key=lambda item: -abs(item[1])))


def monte_carlo_stats(names: tuple[str, ...], values: np.ndarray, clearance: np.ndarray,
                      verdict: ChunkVerdict, strapons: tuple[str, ...]) -> MonteCarloStats:
    """Statistics of per-sample clearances ``clearance`` (n,) and their one verdict.

    A failure is a sample whose ``verdict.failure_class`` is not ``none``: a
    failure-class contact, below the requirement or a failed integration (its
    clearance NaN: left out of the quantiles and the ranking, counted as a
    failure).
    """
    n = int(clearance.size)
    fails = verdict.fails
    collisions = int(np.count_nonzero(fails))
    by_strapon = {s: {k: int(np.count_nonzero(verdict.strapon_class[:, j] == k))
                      for k in FAILURE_CLASSES} for j, s in enumerate(strapons)}
    after_by = {s: int(np.count_nonzero(verdict.pair_after_clear_of(j)))
                for j, s in enumerate(strapons)}
    p, ci, upper = collision_probability(collisions, n)
    ok = np.isfinite(clearance)
    c = clearance[ok] if ok.any() else np.array([np.nan])
    quant = {f"{100 * q:g}%": float(np.quantile(c, q)) for q in QUANTILES}
    quant["min"] = float(c.min())
    return MonteCarloStats(n, collisions, p, ci, upper, quant,
                           influence_ranking(names, values[ok], clearance[ok]) if ok.sum() > 2
                           else tuple((name, 0.0) for name in names),
                           class_counts(verdict.failure_class), by_strapon,
                           int(np.count_nonzero(verdict.pair_after_clear)), after_by)
