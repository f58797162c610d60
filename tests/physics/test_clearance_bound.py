"""The axis-segment lower bound is never above the exact clearance (property test).

On a dense random set of poses (positions within a few metres, any
attitude, overlaps included) and random body shapes (nozzle frusta and
skirts, short and long noses), the bound of
:mod:`sepcasadi.model.clearance_bound` is at most the 41-station clearance
of :func:`sepcasadi.model.clearance.clearance`, in both directions; it is
attained (to its rounding margin) by parallel cylinders side by side, and
its slack is small where it matters (near contact).
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from sepcasadi.model.clearance import SurfaceParams, clearance
from sepcasadi.model.clearance_bound import MARGIN, axis_distance, clearance_bound
from sepcasadi.model.rigid_body import BodyState

LENGTHS = (0.6, 8.0, 1.5)  # nominal lengths that share out the stations
N_STATIONS = 41


def _surface(d: ca.SX) -> SurfaceParams:
    return SurfaceParams(x_aft=d[0], x_nose=d[1], radius=d[2], nose_length=d[3],
                         aft_length=d[4], aft_radius=d[5])


@pytest.fixture(scope="module")
def pair_function() -> ca.Function:
    """(x_a, x_b, shape_a, shape_b) -> (exact a from b, exact b from a, bound, axis distance)."""
    xa, xb = ca.SX.sym("xa", 13), ca.SX.sym("xb", 13)
    da, db = ca.SX.sym("da", 6), ca.SX.sym("db", 6)
    a, b = BodyState.from_vector(xa), BodyState.from_vector(xb)
    sa, sb = _surface(da), _surface(db)
    outs = [clearance(a, sa, b, sb, N_STATIONS, LENGTHS),
            clearance(b, sb, a, sa, N_STATIONS, LENGTHS),
            clearance_bound(a, sa, b, sb), axis_distance(a, sa, b, sb)]
    return ca.Function("pair", [xa, xb, da, db], [ca.vertcat(*outs)])


def _shapes(rng: np.random.Generator, n: int) -> np.ndarray:
    x_aft = rng.uniform(-9.0, -3.0, n)
    x_nose = rng.uniform(3.0, 10.0, n)
    radius = rng.uniform(0.4, 1.8, n)
    nose = rng.uniform(0.3, 2.5, n)
    aft = rng.uniform(0.0, 1.0, n)
    r_aft = radius * rng.uniform(0.3, 1.3, n)  # nozzle frusta and skirts
    return np.column_stack([x_aft, x_nose, radius, nose, aft, r_aft])


def _poses(rng: np.random.Generator, n: int, spread: float) -> np.ndarray:
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    x = np.zeros((n, 13))
    x[:, 0:3] = rng.uniform(-spread, spread, (n, 3))
    x[:, 6:10] = q
    return x


@pytest.mark.parametrize("spread", [2.0, 5.0, 12.0])
def test_bound_never_above_exact(pair_function, spread):
    """20,000 random poses and shapes per spread: bound <= both exact clearances."""
    rng = np.random.default_rng(int(spread * 1000))
    n = 20_000
    fm = pair_function.map(n)
    xa, xb = _poses(rng, n, spread), _poses(rng, n, 0.3)
    out = np.array(fm(xa.T, xb.T, _shapes(rng, n).T, _shapes(rng, n).T))
    exact = np.minimum(out[0], out[1])
    bound = out[2]
    excess = bound - exact
    assert np.isfinite(out).all()
    assert excess.max() <= 0.0, f"bound above the clearance by {excess.max():.3e} m"
    near = exact < 0.5
    assert near.sum() > 100 and (exact < 0).sum() > 10  # near contact and overlaps sampled
    # useful, not vacuous: near contact the median slack is well under a metre
    assert np.median(exact[near] - bound[near]) < 0.5


def test_bound_attained_by_parallel_cylinders(pair_function):
    """Two equal cylinders side by side (overlapping axially): the bound is the gap."""
    xa, xb = np.zeros(13), np.zeros(13)
    xa[6], xb[6] = 1.0, 1.0
    xa[1] = 3.05  # axes 3.05 m apart; radii 1.5 each: gap 0.05 m
    shape = np.array([-8.0, 9.0, 1.5, 2.0, 0.0, 1.5])
    out = np.array(pair_function(xa, xb, shape, shape)).ravel()
    assert out[3] == pytest.approx(3.05, abs=1e-12)
    assert min(out[0], out[1]) == pytest.approx(0.05, abs=1e-9)
    assert out[2] == pytest.approx(0.05 - MARGIN, abs=1e-12)
