"""The rk4 backend's refinement between grid samples, for whole chunks at once (numpy).

:mod:`sepcasadi.runtime.hazard`'s metric, vectorised over samples: each
function takes ``ch``, whose ``ch.rows(blocks, s, t)`` gives the rows of the
block Functions ``blocks`` (by the number k of times per sample) of samples
``s`` (q,) at times ``t`` (q, k) as (q, rows, k) (the rk4 chunk, cubic
Hermite states between its grid samples; row 0 is the one refined), and the
row on the grid. What each refines, as the accurate path does:

- an event (:func:`first_down`, :func:`root`): the bracket of the first sign
  change on the grid, by :data:`R_ROOT` rounds of :data:`K_ROOT` samples
  then the chord;
- the minimum over [t_rel, t_end] (:func:`minimum`): the two ends and, over
  the two grid intervals around each, every local minimum of the samples
  inside within ``REFINE_WITHIN`` of the lowest one inside and that lowest
  one, by :data:`N_ROUNDS` rounds of :data:`N_SUB` samples, each round over
  the two sub-intervals around the last one's best;
- the first contact (:func:`contact`): the first sign change on the grid and
  every local minimum of the samples below ``DIP_WITHIN`` before it, refined
  as for the minimum; a dip reaching zero has its contact at the zero before
  it; the earliest counts. :func:`contact_by_minimum`: a minimum at or below
  zero with no contact at or before it has its contact at the zero before it.

Per round, one mapped call for all brackets of a chunk: no Python per sample.
"""

from __future__ import annotations

from typing import Protocol

import casadi as ca
import numpy as np

from sepcasadi.runtime.hazard_refine import DIP_WITHIN, REFINE_WITHIN
from sepcasadi.runtime.hazard_refine import local_minimum_mask as local_minima

N_SUB = 17  # samples of the clearance over a minimum's bracket, per round
N_ROUNDS = 3  # rounds, each over the two sub-intervals around the last round's best
K_ROOT = 8  # samples inside an event's bracket, per round
R_ROOT = 2  # rounds, then the chord
#: Times per sample of the calls here: the block Functions must exist for each.
K_USED = (1, 2, K_ROOT, N_SUB)

Blocks = dict[int, ca.Function]


class Rows(Protocol):
    """Rows between grid samples (the rk4 chunk)."""

    def rows(self, blocks: Blocks, s: np.ndarray, t: np.ndarray) -> np.ndarray:
        """Rows of ``blocks[k]`` at times ``t`` (q, k) of samples ``s`` (q,) -> (q, rows, k)."""


def root(ch: Rows, blocks: Blocks, r: int, sign: float, s: np.ndarray, a: np.ndarray,
         b: np.ndarray, va: np.ndarray, vb: np.ndarray) -> np.ndarray:
    """Time in [a, b] where ``sign * row r`` of samples ``s`` falls to zero (va > 0 >= vb)."""
    u = np.arange(1, K_ROOT + 1) / (K_ROOT + 1)
    idx = np.arange(len(s))
    for _ in range(R_ROOT):
        tq = a[:, None] + (b - a)[:, None] * u[None, :]
        v = sign * ch.rows(blocks, s, tq)[:, r, :]
        tt = np.hstack([a[:, None], tq, b[:, None]])
        vv = np.hstack([va[:, None], v, vb[:, None]])
        j = np.argmax(vv <= 0, axis=1)  # >= 1: vb <= 0 < va
        a, va, b, vb = tt[idx, j - 1], vv[idx, j - 1], tt[idx, j], vv[idx, j]
    return b - vb * (b - a) / np.where(vb != va, vb - va, -1.0)


def first_down(ch: Rows, blocks: Blocks, r: int, sign: float, t: np.ndarray,
               v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """First time ``sign * v`` (m, len(t)) falls to zero or below, refined; found.

    Not found: ``t[-1]``.
    """
    w = sign * v
    nonpos = w <= 0
    found = nonpos.any(axis=1)
    j = np.argmax(nonpos, axis=1)
    out = np.where(found, t[0], t[-1]).astype(float)
    s = np.flatnonzero(found & (j > 0))
    if s.size:
        out[s] = root(ch, blocks, r, sign, s, t[j[s] - 1], t[j[s]], w[s, j[s] - 1], w[s, j[s]])
    return out, found


def bracket_minimum(ch: Rows, blocks: Blocks, s: np.ndarray, lo: np.ndarray,
                    hi: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(value, time, rows there) of the smallest row 0 of samples ``s`` on [lo, hi] found.

    :data:`N_ROUNDS` rounds of :data:`N_SUB` samples (the ends included), each
    over the two sub-intervals around the previous round's best.
    """
    u = np.linspace(0.0, 1.0, N_SUB)
    r = np.arange(len(s))
    best_v, best_t = np.full(len(s), np.inf), np.full(len(s), np.nan)
    best_rows = None
    for _ in range(N_ROUNDS):
        tq = lo[:, None] + (hi - lo)[:, None] * u[None, :]
        rq = ch.rows(blocks, s, tq)  # (q, rows, N_SUB)
        k = np.argmin(rq[:, 0, :], axis=1)
        if best_rows is None:
            best_rows = np.full((len(s), rq.shape[1]), np.nan)
        better = rq[r, 0, k] < best_v
        best_v[better], best_t[better] = rq[r, 0, k][better], tq[r, k][better]
        best_rows[better] = rq[r, :, k][better]
        lo, hi = tq[r, np.maximum(k - 1, 0)], tq[r, np.minimum(k + 1, N_SUB - 1)]
    return best_v, best_t, best_rows


def minimum(ch: Rows, blocks: Blocks, c: np.ndarray, th: np.ndarray, t_rel: np.ndarray,
            t_end: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(value, time, rows there) of the minimum of row 0 over [t_rel, t_end] (m,), per sample.

    ``c`` (m, len(th)): row 0 on the grid ``th``. Candidates (module): the
    ends and the refined local minima of the samples inside within
    ``REFINE_WITHIN`` of the lowest one inside, and that one.
    """
    m, n = c.shape
    s_all = np.arange(m)
    ends = ch.rows(blocks, s_all, np.stack([t_rel, t_end], axis=1))  # (m, rows, 2)
    inside = (th[None, :] > t_rel[:, None]) & (th[None, :] < t_end[:, None])
    c_in = np.where(inside, c, np.inf)
    pick = inside & local_minima(c) & (c <= c_in.min(axis=1)[:, None] + REFINE_WITHIN)
    has = np.flatnonzero(inside.any(axis=1))
    pick[has, np.argmin(c_in[has], axis=1)] = True
    s, j = np.nonzero(pick)
    lo = np.maximum(th[np.maximum(j - 1, 0)], t_rel[s])
    hi = np.minimum(th[np.minimum(j + 1, n - 1)], t_end[s])
    if s.size:
        val, t, rows = bracket_minimum(ch, blocks, s, lo, hi)
    else:
        val, t, rows = np.zeros(0), np.zeros(0), np.zeros((0, ends.shape[1]))
    who = np.r_[s_all, s_all, s]
    cand_v = np.r_[ends[:, 0, 0], ends[:, 0, 1], val]
    order = np.lexsort((cand_v, who))  # by sample, lowest first
    first = order[np.searchsorted(who[order], s_all)]
    cand_t = np.r_[t_rel, t_end, t]
    cand_rows = np.vstack([ends[:, :, 0], ends[:, :, 1], rows])
    return cand_v[first], cand_t[first], cand_rows[first]


def contact(ch: Rows, blocks: Blocks, th: np.ndarray, c: np.ndarray) -> np.ndarray:
    """First time row 0 (``c`` (m, len(th)) on the grid ``th``) reaches zero; inf: never.

    The first sign change on the grid, refined, and each local minimum of the
    samples below ``DIP_WITHIN`` before it: if its refined minimum reaches
    zero, the zero before it (a dip between samples, which a sampled history
    misses; measured: a 1.35 s strap-on/strap-on contact the accurate path's
    5 ms grid missed and a 1 ms grid found). The earliest.
    """
    m, n = c.shape
    t_hit, found = first_down(ch, blocks, 0, 1.0, th, c)
    t_hit = np.where(found, t_hit, np.inf)
    last = np.where(found, np.argmax(c <= 0, axis=1), n)
    col = np.arange(n)[None, :]
    s, j = np.nonzero(local_minima(c) & (col >= 1) & (col < last[:, None]) & (c < DIP_WITHIN))
    if s.size:
        val, t_star, _ = bracket_minimum(ch, blocks, s, th[j - 1], th[np.minimum(j + 1, n - 1)])
        dip = val <= 0
        s, j = s[dip], j[dip]
        if s.size:  # c(th[j - 1]) > 0 >= val: before the first sampled zero
            t_dip = root(ch, blocks, 0, 1.0, s, th[j - 1], t_star[dip], c[s, j - 1], val[dip])
            np.minimum.at(t_hit, s, t_dip)
    return t_hit


def contact_by_minimum(ch: Rows, blocks: Blocks, th: np.ndarray, c: np.ndarray,
                       val: np.ndarray, t_min: np.ndarray, t_hit: np.ndarray) -> np.ndarray:
    """``t_hit`` (inf: none), where the minimum ``val`` at ``t_min`` is at or below zero
    with no contact at or before ``t_min``: the zero of row 0 on [last grid sample
    before ``t_min``, ``t_min``] (``c`` on the grid ``th``; its samples there are
    above zero, else a contact would be at or before it).
    """
    out = t_hit.copy()
    s = np.flatnonzero((val <= 0) & ~(t_hit <= t_min))
    if s.size:
        i = np.maximum(np.searchsorted(th, t_min[s], side="left") - 1, 0)
        out[s] = root(ch, blocks, 0, 1.0, s, th[i], t_min[s], c[s, i], val[s])
    return out
