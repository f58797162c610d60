"""Subset simulation (Au & Beck 2001): a rare-failure estimate that needs no design point.

The failure event ``{g(z) <= 0}`` in the standard normal space is reached
through nested intermediate events ``{g <= b_1} > {g <= b_2} > ... ``: each
level keeps the fraction ``p0`` (0.1) of its ``n`` samples with the
smallest ``g`` (the threshold ``b_j`` their largest), and grows them back
to ``n`` samples by Markov chains that leave the standard normal density
conditional on the level invariant (the component-wise "modified
Metropolis" move: a uniform proposal around each coordinate, accepted by
the ratio of the normal densities, then the whole candidate kept only if it
stays in the level). With ``m`` levels before the last::

    p = p0^m * P(g <= 0 | level m)

Its coefficient of variation follows Au & Beck (Eq. 29 there): level ``j``
contributes ``(1 - p_j) / (n p_j) (1 + gamma_j)``, ``gamma_j`` from the
chains' correlation (estimated from the indicator's autocovariance along
the chains); the levels' CoVs add in quadrature (an upper-bound
approximation, the levels being treated as uncorrelated). The 95 % interval
is ``p exp(+- z_0.975 * cov)`` (lognormal: subset simulation's error is
multiplicative); it is as good as the chains' mixing, which the tests check
against a closed form.

``g`` is vectorised: ``g(z)`` for rows ``z`` (m, k) returns (m,) values
(NaN counts as failure: a failed integration is a failure).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.stats import norm

LimitState = Callable[[np.ndarray], np.ndarray]


@dataclass(frozen=True)
class SubsetEstimate:
    """The subset-simulation estimate (module docstring)."""

    p: float
    cov: float
    ci95: tuple[float, float] | None
    thresholds: tuple[float, ...]  # b_1 .. b_m [units of g]
    n_per_level: int
    evaluations: int
    acceptance: tuple[float, ...]  # per level, the chains' acceptance rate
    reached: bool  # the last level reached g <= 0
    reason: str


def _g(g: LimitState, z: np.ndarray) -> np.ndarray:
    v = np.asarray(g(z), dtype=float)
    return np.where(np.isnan(v), -np.inf, v)


def _gamma(ind: np.ndarray, p: float) -> float:
    """Au & Beck's correlation factor of the chains' indicators ``ind`` (chains, length)."""
    nc, length = ind.shape
    if length < 2 or p <= 0 or p >= 1:
        return 0.0
    r0 = p * (1 - p)
    out = 0.0
    for k in range(1, length):
        r = float(np.mean(ind[:, :-k] * ind[:, k:])) - p * p
        out += 2 * (1 - k / length) * r / r0
    return max(out, 0.0)


def subset_simulation(g: LimitState, k: int, n: int = 1000, p0: float = 0.1,
                      max_levels: int = 12, spread: float = 1.0, seed: int = 0
                      ) -> SubsetEstimate:
    """Estimate ``P(g(z) <= 0)``, ``z ~ N(0, I_k)`` (module docstring).

    Parameters
    ----------
    g
        Vectorised limit state.
    k
        Dimension of ``z``.
    n, p0
        Samples per level and the level probability (``n p0`` chains).
    max_levels
        Levels at most (then ``reached`` is False: ``p`` is only a bound, ``p0^m``).
    spread
        Half-width of the uniform proposal per coordinate.
    seed
        Random seed.
    """
    rng = np.random.default_rng(seed)
    n_seed = max(1, int(round(n * p0)))
    steps = n // n_seed
    z = rng.standard_normal((n, k))
    v = _g(g, z)
    evals = n
    p = 1.0
    cov2 = 0.0
    thresholds: list[float] = []
    acc: list[float] = []
    ind_chain = None
    for _ in range(max_levels):
        order = np.argsort(v)
        b = float(v[order[n_seed - 1]])
        if b <= 0:
            pf = float(np.mean(v <= 0))
            gam = 0.0 if ind_chain is None else _gamma(ind_chain(0.0), pf)
            p *= pf
            cov2 += (1 - pf) / (n * pf) * (1 + gam)
            return _done(p, cov2, thresholds, n, evals, acc, True, "reached g <= 0")
        thresholds.append(b)
        gam = 0.0 if ind_chain is None else _gamma(ind_chain(b), p0)
        cov2 += (1 - p0) / (n * p0) * (1 + gam)
        p *= p0
        seeds, vs = z[order[:n_seed]], v[order[:n_seed]]
        chains_z = np.empty((n_seed, steps, k))
        chains_v = np.empty((n_seed, steps))
        cur, cur_v = seeds.copy(), vs.copy()
        accepted = 0
        for s in range(steps):
            cand = cur + rng.uniform(-spread, spread, cur.shape)
            keep = rng.random(cur.shape) < np.exp(0.5 * (cur ** 2 - cand ** 2))
            cand = np.where(keep, cand, cur)
            moved = np.any(keep, axis=1)
            cv = cur_v.copy()
            if moved.any():
                cv[moved] = _g(g, cand[moved])
                evals += int(moved.sum())
            ok = moved & (cv <= b)
            cur = np.where(ok[:, None], cand, cur)
            cur_v = np.where(ok, cv, cur_v)
            accepted += int(ok.sum())
            chains_z[:, s], chains_v[:, s] = cur, cur_v
        acc.append(accepted / (n_seed * steps))
        z = chains_z.reshape(-1, k)
        v = chains_v.reshape(-1)
        n = len(v)

        def ind_chain(level: float, cv: np.ndarray = chains_v) -> np.ndarray:
            return (cv <= level).astype(float)
    return _done(p, cov2, thresholds, n, evals, acc, False,
                 f"g <= 0 not reached in {max_levels} levels: p is only below p0^m")


def _done(p: float, cov2: float, thresholds: list[float], n: int, evals: int,
          acc: list[float], reached: bool, reason: str) -> SubsetEstimate:
    cov = math.sqrt(cov2)
    half = float(norm.ppf(0.975)) * cov
    ci = (p * math.exp(-half), p * math.exp(half)) if reached and p > 0 else None
    return SubsetEstimate(p, cov, ci, tuple(thresholds), n, evals, tuple(acc), reached, reason)
