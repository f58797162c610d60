"""The hazard metric's refinement between output samples: events, minima and contacts.

What :mod:`sepcasadi.runtime.hazard` computes between output times ("How it
is computed" there): each function reads one clearance (or indicator) row
``k`` of a :class:`~sepcasadi.runtime.hermite.BetweenSamples` (the cubic
Hermite interpolant of the states) and its samples ``c`` on the grid ``t``.
:func:`local_minimum_mask` is shared with the Monte Carlo refinement, which
applies it to a chunk.
"""

from __future__ import annotations

import numpy as np

from sepcasadi.runtime.hermite import BetweenSamples

#: Local minima of the samples refined for the minimum: those within this of
#: the lowest [m] (far above the largest sampling shortfall, max|c''| dt^2 / 8,
#: 1.7 mm on a 5 ms grid; see "How it is computed" in :mod:`sepcasadi.runtime.hazard`).
REFINE_WITHIN = 0.02
#: A local minimum of the samples below this [m] is refined to look for a
#: contact between samples (same reasoning).
DIP_WITHIN = 0.02


def event(t: np.ndarray, v: np.ndarray, bs: BetweenSamples, k: int | None,
           sign: float) -> tuple[float, bool]:
    """First time ``sign * v`` falls to zero or below (refined between samples), found.

    ``k`` is v's position in ``bs`` (None: v is not available; the event is at t0).
    """
    if k is None:
        return float(t[0]), True
    hit = np.flatnonzero(sign * v <= 0)
    if not hit.size:
        return float(t[-1]), False
    j = int(hit[0])
    return (float(t[0]) if j == 0 else bs.root(t[j - 1], t[j], k, sign)), True


def local_minimum_mask(c: np.ndarray) -> np.ndarray:
    """Mask of the samples not above either neighbour, along the last axis (ends against +inf).

    Shared with the Monte Carlo refinement, which applies it to a chunk (m, n).
    """
    c = np.asarray(c, dtype=float)
    pad = np.full(c.shape[:-1] + (1,), np.inf)
    return ((c <= np.concatenate([pad, c[..., :-1]], axis=-1))
            & (c <= np.concatenate([c[..., 1:], pad], axis=-1)))


def local_minima(c: np.ndarray, inside: np.ndarray) -> np.ndarray:
    """Positions in ``inside`` (sample indices) of c's local minima on the grid, lowest first."""
    mins = inside[local_minimum_mask(c)[inside]]
    return mins[np.argsort(c[mins], kind="stable")]


def bracket_minimum(t: np.ndarray, bs: BetweenSamples, k: int, j: int, t_lo: float,
                     t_hi: float) -> tuple[float, float]:
    """(clearance, time) of the golden-section minimum over the two intervals around sample j."""
    lo, hi = max(t[max(j - 1, 0)], t_lo), min(t[min(j + 1, len(t) - 1)], t_hi)
    t_star, c_star = bs.minimum(lo, hi, k)
    return float(c_star), float(t_star)


def minimum(t: np.ndarray, c: np.ndarray, bs: BetweenSamples, k: int, t_rel: float,
             t_end: float) -> tuple[float, float]:
    """(clearance, time) of the minimum over [t_rel, t_end], between samples too.

    Every local minimum of the samples within ``REFINE_WITHIN`` of the lowest
    one is refined (the lowest sample need not bracket the lowest minimum: two
    dips a few millimetres apart on the grid can swap order in between).
    """
    best = min((float(bs.at(t_rel)[k]), t_rel), (float(bs.at(t_end)[k]), t_end))
    inside = np.flatnonzero((t > t_rel) & (t < t_end))
    if inside.size:
        mins = np.append(local_minima(c, inside), inside[np.argmin(c[inside])])
        for j in np.unique(mins[c[mins] <= c[inside].min() + REFINE_WITHIN]):
            best = min(best, (float(c[j]), float(t[j])),
                       bracket_minimum(t, bs, k, int(j), t_rel, t_end))
    return best


def first_contact(t: np.ndarray, c: np.ndarray, bs: BetweenSamples, k: int) -> float | None:
    """First time clearance row ``k`` reaches zero, also in a dip between samples.

    A dip: a local minimum of the samples above zero but below ``DIP_WITHIN``
    whose refined minimum is not; the contact is the zero before it.
    """
    hits = []
    down = np.flatnonzero(c <= 0)
    if down.size:
        j = int(down[0])
        hits.append(float(t[0]) if j == 0 else bs.root(t[j - 1], t[j], k, 1.0))
    last = int(down[0]) if down.size else len(t)
    for j in local_minima(c, np.arange(1, last)):
        if c[j] >= DIP_WITHIN:
            break
        c_star, t_star = bracket_minimum(t, bs, k, int(j), t[0], t[-1])
        if c_star <= 0:
            hits.append(bs.root(t[j - 1], t_star, k, 1.0))  # c(t[j-1]) > c(t[j]) > 0
    return min(hits) if hits else None


def contact_before(t: np.ndarray, bs: BetweenSamples, k: int, t_min: float) -> float:
    """The zero of row ``k`` before ``t_min``, where it is <= 0 but no contact was found.

    That happens when the minimum, refined next to an end of the hazard
    interval, is not a local minimum of the whole grid's samples; the sample
    before ``t_min`` is then > 0 (else a sampled zero would be the contact).
    """
    j = max(int(np.searchsorted(t, t_min)) - 1, 0)
    return bs.root(float(t[j]), t_min, k, 1.0) if t_min > t[j] else t_min
