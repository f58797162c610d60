"""The weighted (importance-sampling) estimate of a failure probability, in log space.

With ``n`` proposal samples, failure indicators ``F_i`` and weights
``w_i = p(z_i) / q(z_i)`` (given as ``log w_i``):

- ``p = mean(w F)``, its standard error ``se = std(w F) / sqrt(n)`` and the
  95 % interval ``p +- z_0.975 se`` (normal approximation, the quantile from
  scipy; the lower end clipped at 0). Sums run on ``w / max w`` so nothing
  under- or overflows;
- Kish's effective sample size ``(sum w)^2 / sum w^2``, over all samples
  and over the failures only (how many failures the estimate effectively
  rests on);
- per failure mode, the share of the weighted failures.

The estimate is ``reliable: false``, with the reason, when the failures'
effective sample size is below ``min_ess`` (30), when no proposal sample
fails, or when the weights are degenerate (a non-finite weight, or a zero
standard error with failures present). Without failures or with degenerate
weights there is no interval (``ci95`` None): a zero-width interval is
never reported; with too few effective failures the interval is kept,
marked unreliable.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.special import logsumexp
from scipy.stats import norm

MIN_ESS = 30.0


@dataclass(frozen=True)
class WeightedEstimate:
    """The weighted estimate (module docstring)."""

    n: int
    failures: int
    p: float
    log10_p: float  # exact where p underflows to 0 (-inf: no failure)
    se: float
    ci95: tuple[float, float] | None
    ess: float
    ess_failures: float
    mode_shares: dict[str, float]  # share of the weighted failures per mode
    mode_counts: dict[str, int]
    reliable: bool
    reason: str


def _kish(log_w: np.ndarray) -> float:
    if log_w.size == 0:
        return 0.0
    return float(math.exp(2.0 * logsumexp(log_w) - logsumexp(2.0 * log_w)))


def weighted_estimate(fails: np.ndarray, log_w: np.ndarray,
                      modes: np.ndarray | None = None, min_ess: float = MIN_ESS
                      ) -> WeightedEstimate:
    """``p``, its interval and effective sample sizes (module docstring).

    Parameters
    ----------
    fails
        ``(n,)`` bool: the sample fails.
    log_w
        ``(n,)`` log likelihood ratios, nominal over proposal.
    modes
        ``(n,)`` a failure-mode label per sample ("" where it does not fail).
    min_ess
        Least effective number of failures of a reliable estimate.
    """
    fails = np.asarray(fails, dtype=bool)
    log_w = np.asarray(log_w, dtype=float)
    n = int(fails.size)
    nf = int(np.count_nonzero(fails))
    finite = bool(np.all(np.isfinite(log_w)))
    ess = _kish(log_w) if finite else 0.0
    lf = log_w[fails]
    ess_f = _kish(lf) if finite else 0.0
    shares: dict[str, float] = {}
    counts: dict[str, int] = {}
    if nf == 0 or not finite or n < 2:
        reason = ("no proposal sample fails" if nf == 0 else
                  "degenerate weights: a weight is not finite" if not finite else
                  "fewer than 2 samples")
        return WeightedEstimate(n, nf, 0.0 if finite else math.nan,
                                -math.inf if finite else math.nan, math.nan, None, ess, ess_f,
                                shares, counts, False, reason)
    top = float(lf.max())
    wf = np.where(fails, np.exp(np.minimum(log_w - top, 0.0)), 0.0)  # w F / max w_F
    scale = math.exp(top)
    p = float(wf.mean()) * scale
    log10_p = (top + math.log(float(wf.mean()))) / math.log(10.0)
    se = float(wf.std(ddof=1)) * scale / math.sqrt(n)
    if modes is not None:
        labels = np.asarray(modes, dtype=object)
        total = wf.sum()
        for m in sorted({str(x) for x in labels[fails]}):
            sel = fails & (labels == m)
            shares[m] = float(wf[sel].sum() / total)
            counts[m] = int(np.count_nonzero(sel))
    if not p > 0:
        return WeightedEstimate(n, nf, p, log10_p, se, None, ess, ess_f, shares, counts, False,
                                f"degenerate weights: p = 10^{log10_p:.1f} underflows")
    if not se > 0:
        return WeightedEstimate(n, nf, p, log10_p, se, None, ess, ess_f, shares, counts, False,
                                "degenerate weights: zero spread of w F")
    half = float(norm.ppf(0.975)) * se
    ci = (max(0.0, p - half), p + half)
    if ess_f < min_ess:
        return WeightedEstimate(n, nf, p, log10_p, se, ci, ess, ess_f, shares, counts, False,
                                f"effective number of failures {ess_f:.1f} < {min_ess:g}")
    return WeightedEstimate(n, nf, p, log10_p, se, ci, ess, ess_f, shares, counts, True,
                            f"effective number of failures {ess_f:.1f} >= {min_ess:g}")
