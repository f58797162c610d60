"""The rk4 backend's vectorised refinement against the accurate path's, on analytic histories.

Expected values: :mod:`sepcasadi.runtime.hazard_refine`'s ``first_contact`` and
``_minimum`` (golden section, regula falsi; one history at a time) on the
same analytic clearance, and where that path is not the reference (a
minimum below zero with no dip contact), the analytic first zero on a dense
grid. No compiler needed: the rows between samples are the analytic
function itself. The histories are a reviewer's (dips between 10 ms
samples, from the measured ``c'' ~ v^2 / a`` of a point sliding past a
corner: a 14 ms wide, 54 mm deep Gaussian reaches ~500 m/s^2).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

from sepcasadi.runtime import hazard_refine as hz
from sepcasadi.runtime.hermite import BetweenSamples
from sepcasadi.studies import monte_carlo_refine as mr

History = Callable[[np.ndarray], np.ndarray]
TH = np.round(np.arange(0.0, 1.3001, 0.01), 10)  # the rk4 clearance grid's 10 ms
# bracket after the rounds: time to 2.5 ms / 16 = 0.16 ms of the best, value
# within c'' dt^2 / 2 = 500 * (2e-5)^2 / 2 = 1e-7 m; a root to ~1e-8 s (chord
# on a 0.06 ms bracket)
TOL_C, TOL_T_MIN, TOL_T_ROOT = 1e-7, 2e-5, 1e-6


def _dip(t: np.ndarray, depth: float, t0: float, width: float) -> np.ndarray:
    return depth * np.exp(-((t - t0) / width) ** 2)


def single(t):
    """One dip between samples: 3.9 mm at both samples, -2 mm between."""
    t = np.asarray(t, float)
    return 0.05 - _dip(t, 0.052, 0.505, 0.01442)


def two_dips(t):
    """The dip above, and a later one sampled lower (1 mm) that stays above zero."""
    return single(t) - _dip(np.asarray(t, float), 0.049, 0.9, 0.05)


def dip_then_down(t):
    """Two dips, then (after the last sample above zero at 0.99 s) a sampled fall to -1 cm."""
    t = np.asarray(t, float)
    ramp = two_dips(0.99) * (1.0 - t) / 0.01 - 0.01 * (t - 0.99) / 0.01
    return np.where(t > 1.0, -0.01, np.where(t > 0.99, ramp, two_dips(t)))


def shallow(t):
    """A dip that stays 4 mm above zero: no contact."""
    return 0.05 - _dip(np.asarray(t, float), 0.046, 0.505, 0.01442)


def edge(t):
    """A narrow dip beside a near-zero parabola (5 ms grid): the sample before the dip
    is not a local minimum, so the contact search does not see it; the minimum
    over [0.101, 0.25] does, below zero."""
    t = np.asarray(t, float)
    return 0.0003 + 5 * (t - 0.095) ** 2 - _dip(t, 0.004, 0.1075, 0.0012)


class FakeChunk:
    """Rows (clearance, a parts code 0) of sample s: ``histories[s]`` at any time."""

    def __init__(self, histories: list[History]) -> None:
        self.histories = histories

    def rows(self, blocks, s: np.ndarray, t: np.ndarray) -> np.ndarray:
        v = np.stack([self.histories[i](ti) for i, ti in zip(s, t, strict=True)])
        return np.stack([v, np.zeros_like(v)], axis=1)


class FakeSamples(BetweenSamples):
    """The accurate path's refinement on one analytic history (row 0)."""

    def __init__(self, c: History) -> None:
        self.c = c

    def at(self, t: float) -> np.ndarray:
        return np.array([float(self.c(t))])


def _first_zero(c: History, lo: float = 0.0, hi: float = 1.3) -> float:
    t = np.linspace(lo, hi, 2_600_001)
    return float(t[np.argmax(c(t) <= 0)])


HISTORIES = [single, two_dips, dip_then_down, shallow]


@pytest.fixture(scope="module")
def chunk():
    """All histories in one chunk: each row must come out as if alone."""
    return FakeChunk(HISTORIES), np.stack([h(TH) for h in HISTORIES])


def test_the_histories_are_what_they_claim():
    c = single(TH)
    assert c.min() > 3e-3 and single(np.linspace(0.5, 0.51, 10001)).min() < -1.9e-3
    c2 = two_dips(TH)
    assert np.argmin(c2) == 90 and c2[50] > c2[90] > 0  # the deeper dip sampled higher
    c3 = dip_then_down(TH)
    assert (c3 > 0).all() == False and np.argmax(c3 <= 0) == 100  # noqa: E712


def test_contacts_are_the_accurate_paths(chunk):
    ch, c = chunk
    got = mr.contact(ch, None, TH, c)
    for r, h in enumerate(HISTORIES):
        want = hz.first_contact(TH, c[r], FakeSamples(h), 0)
        if want is None:
            assert got[r] == np.inf, h.__name__
        else:
            assert got[r] == pytest.approx(want, abs=TOL_T_ROOT), h.__name__
    # the earliest: the dip at 0.50 s, not the later sampled sign change at 1.0 s
    assert got[2] == pytest.approx(_first_zero(single), abs=2e-6)
    assert got[2] < 0.51


def test_minima_are_the_accurate_paths(chunk):
    ch, c = chunk
    t_rel, t_end = np.full(len(c), 0.05), np.full(len(c), 1.2)
    val, t_min, rows = mr.minimum(ch, None, c, TH, t_rel, t_end)
    assert rows.shape == (len(c), 2)
    for r, h in enumerate(HISTORIES):
        want_c, want_t = hz.minimum(TH, c[r], FakeSamples(h), 0, 0.05, 1.2)
        assert val[r] == pytest.approx(want_c, abs=TOL_C), h.__name__
        assert t_min[r] == pytest.approx(want_t, abs=TOL_T_MIN), h.__name__
    assert val[1] == pytest.approx(-0.002, abs=1e-6)  # the higher-sampled, deeper dip


def test_a_minimum_below_zero_without_a_dip_contact_has_its_contact_at_the_zero_before():
    th = np.round(np.arange(0.0, 0.3001, 0.005), 10)
    ch, c = FakeChunk([edge]), edge(th)[None, :]
    t_hit = mr.contact(ch, None, th, c)
    val, t_min, _ = mr.minimum(ch, None, c, th, np.array([0.101]), np.array([0.25]))
    want_c, want_t = hz.minimum(th, c[0], FakeSamples(edge), 0, 0.101, 0.25)
    assert val[0] == pytest.approx(want_c, abs=TOL_C) and want_c < -2e-3
    assert t_min[0] == pytest.approx(want_t, abs=TOL_T_MIN)
    assert t_hit[0] == np.inf  # the sample before the dip is no local minimum
    got = mr.contact_by_minimum(ch, None, th, c, val, t_min, t_hit)
    assert got[0] == pytest.approx(_first_zero(edge, 0.1, 0.11), abs=1e-7)
    # a contact at or before the minimum stands
    kept = mr.contact_by_minimum(ch, None, th, c, val, t_min, np.array([0.05]))
    assert kept[0] == 0.05


def test_local_minima_match_the_accurate_paths():
    rng = np.random.default_rng(0)
    c = np.round(rng.normal(size=(5, 40)), 1)  # ties included
    mask = mr.local_minima(c)
    for r in range(5):
        want = hz.local_minima(c[r], np.arange(40))
        np.testing.assert_array_equal(np.flatnonzero(mask[r]), np.sort(want))
