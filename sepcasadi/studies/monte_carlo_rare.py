"""Rare events: importance sampling around a design point when plain sampling sees no failure.

Every dispersed draw is the image of a standard normal number ``z_j``
(:meth:`~sepcasadi.studies.dispersion.DispersionPlan.shifted_samples`), so
the failure region ``{z: clearance(z) < requirement or collision}`` lives in
the standard normal space, where the most probable failure point (the design
point ``z*``, FORM) is the failure point nearest the origin. The proposal is
``N(z*, I)``: half its samples fall beyond the limit state near ``z*``, and
each is weighted by the likelihood ratio ``w = exp(-z . z* + |z*|^2 / 2)``.

Design point: why not the worst-case NLP. The worst-case search
(:mod:`sepcasadi.studies.worst_case`) maximises the hazard over a box of
aero multipliers: it finds the *worst* point of a box, not the *most
probable failure*, and not in the space the dispersions are drawn in (masses,
springs, rates, ...). Here instead (:func:`design_point`):

1. direction: a least-squares linear fit ``c ~ a + b . z`` of the plain
   samples' clearances (already computed; the clearance is close to linear
   in small dispersions, which the fit's R^2 reports): the linear limit
   state's design point lies along ``-b`` (towards smaller clearance);
2. distance: the limit state ``c(s u) = requirement`` along that unit
   direction ``u`` by the secant method on real runs (a few trajectories),
   so the proposal sits on the actual limit state, not the extrapolated one.

Estimate ``p = mean(w F)`` with a normal-approximation 95 % interval from
the sample standard deviation of ``w F`` (CLT; the quantile from scipy),
and the effective sample size ``(sum w)^2 / sum w^2``. The interval is only
as good as the proposal: the tests check it against plain sampling and
against a closed form.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from scipy.stats import norm

#: ``clearance_of(z) -> (clearance [m], failed?)`` of one point of the standard normal space
ClearanceOf = Callable[[np.ndarray], tuple[float, bool]]


@dataclass(frozen=True)
class DesignPoint:
    """The proposal's centre ``z`` and how it was found."""

    z: np.ndarray
    beta: float  # |z|, the FORM reliability index
    clearance_m: float  # clearance evaluated at z
    fit_r2: float  # R^2 of the linear fit that gave the direction
    runs: int  # trajectories spent on the line search


@dataclass(frozen=True)
class ImportanceEstimate:
    """An importance-sampling estimate of the probability of failure."""

    n: int
    failures: int  # proposal samples that failed
    p_collision: float
    p_collision_ci95: tuple[float, float]
    effective_n: float
    design: DesignPoint
    #: per failure class of the one verdict, the weighted estimate ``mean(w [class])``
    #: (they sum to ``p_collision``); empty when no classes were given
    p_by_class: dict[str, float] = field(default_factory=dict)


def design_point(z: np.ndarray, clearance: np.ndarray, requirement_m: float,
                 clearance_of: ClearanceOf, mask: np.ndarray, steps: int = 8) -> DesignPoint:
    """The design point of the limit state ``clearance = requirement`` (module docstring).

    ``z`` (n, k) and ``clearance`` (n,) are the plain samples (finite ones
    used); ``mask`` marks the entries that are random (the others stay 0).
    """
    ok = np.isfinite(clearance)
    zk, c = z[ok][:, mask], clearance[ok]
    design = np.column_stack([np.ones(len(c)), zk])
    coef, *_ = np.linalg.lstsq(design, c, rcond=None)
    resid = c - design @ coef
    r2 = 1.0 - float(resid @ resid) / max(float(((c - c.mean()) ** 2).sum()), 1e-300)
    b = np.zeros(z.shape[1])
    b[mask] = coef[1:]
    if not np.any(b):
        raise ValueError("the clearance does not vary with the dispersed parameters")
    u = -b / np.linalg.norm(b)

    def g(s: float) -> float:
        value, failed = clearance_of(s * u)
        return -1.0 if failed and not np.isfinite(value) else value - requirement_m

    s0 = max((coef[0] - requirement_m) / np.linalg.norm(b), 0.5)  # the linear guess
    s1 = 1.1 * s0
    g0, g1 = g(s0), g(s1)
    runs = 2
    for _ in range(steps):
        if g1 == g0 or abs(g1) < 1e-6:
            break
        s0, s1, g0 = s1, max(s1 - g1 * (s1 - s0) / (g1 - g0), 0.0), g1
        g1 = g(s1)
        runs += 1
    return DesignPoint(s1 * u, float(s1), g1 + requirement_m, r2, runs)


def importance_estimate(fails: np.ndarray, log_weight: np.ndarray, design: DesignPoint,
                        failure_class: np.ndarray | None = None) -> ImportanceEstimate:
    """``p = mean(w F)`` and its 95 % normal-approximation interval (module docstring).

    ``failure_class``: each proposal sample's class (the one verdict,
    :mod:`~sepcasadi.studies.monte_carlo_verdict`; ``none`` where it passes),
    for the per-class estimates.
    """
    n = int(fails.size)
    w = np.exp(log_weight)
    wf = w * fails
    p = float(wf.mean())
    half = float(norm.ppf(0.975) * wf.std(ddof=1) / np.sqrt(n)) if n > 1 else float("inf")
    ess = float(w.sum() ** 2 / (w @ w))
    by_class = {} if failure_class is None else {
        str(k): float((w * (failure_class == k)).mean())
        for k in np.unique(failure_class[fails])}
    return ImportanceEstimate(n, int(np.count_nonzero(fails)), p,
                              (max(0.0, p - half), p + half), ess, design, by_class)
