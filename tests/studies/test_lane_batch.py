"""The lane kernels (8 samples per call, SIMD where the compiler can) against CasADi's scalar code.

Claim: a lane kernel performs CasADi's statements in CasADi's order on each
sample, so it gives CasADi's numbers; the RK4 trajectories of
:mod:`sepcasadi.runtime.batch_simd` match those of
:mod:`sepcasadi.runtime.batch_rk` (CasADi's map of its generated C) on
dispersed samples within :data:`TOL` (measured: identical to the last bit),
with the native (vectorised) build and with the scalar build a lane batch
takes when the compiler refuses a native flag; the study's rk4 runner then
falls back to CasADi's map, with the same metric.
"""

from __future__ import annotations

import ctypes

import casadi as ca
import numpy as np
import pytest

from sepcasadi.problem.loader import load_problem
from sepcasadi.runtime import simd
from sepcasadi.runtime.batch_simd import lane_batch
from sepcasadi.runtime.compiler import cached_library, find_compiler
from sepcasadi.studies.monte_carlo_eval import sample_evaluator
from sepcasadi.studies.monte_carlo_fast import fast_runner
from tests.conftest import PROBLEMS

needs_cc = pytest.mark.skipif(find_compiler() is None, reason="no C compiler found")
TOL = 1e-12  # relative and absolute (m, m/s, ...): the tolerance claimed; measured 0
N = 12  # dispersed samples: one full block of 8 lanes and a partial one


def _lanes(fun: ca.Function, opt: str, tmp_path, monkeypatch):  # noqa: ANN202 - ctypes fn
    monkeypatch.setenv("SEPCASADI_CACHE", str(tmp_path / "cache"))
    text = simd.lane_kernel(fun, "k_lanes", size=3)  # tiny loops: values cross loops
    lib, _ = cached_library(find_compiler(), "k", {"k.c": (text, opt)})
    return ctypes.CDLL(str(lib)).k_lanes


def _awkward() -> ca.Function:
    x, y = ca.SX.sym("x"), ca.SX.sym("y")
    r = ca.sqrt(ca.fabs(x) + 1) * ca.fmin(x, y) - ca.fmax(x, 2 * y)
    r += ca.if_else(ca.logic_and(x > 0, y < 1), ca.exp(y), ca.atan2(y, x)) + ca.sin(x) ** 2
    r += ca.logic_or(x < -1, y > 3) * ca.tanh(x * y) + ca.log1p(ca.fabs(y))
    return ca.Function("awkward", [x, y], [r, ca.fmin(r, x)])


@needs_cc
@pytest.mark.parametrize("native", [True, False], ids=["native", "scalar"])
def test_lane_kernel_is_casadi_to_the_last_bit(native, tmp_path, monkeypatch):
    fun = _awkward()
    opt = simd.native_opt(find_compiler()) if native else simd.SCALAR_OPT
    kernel = _lanes(fun, opt, tmp_path, monkeypatch)
    rng = np.random.default_rng(3)
    for _ in range(4):
        xy = rng.normal(scale=3.0, size=(2, simd.LANES))
        xy[:, 0] = [np.nan, 1.0]
        xy[:, 1] = [0.5, np.inf]
        args = (ctypes.POINTER(ctypes.c_double) * 2)(
            *[np.ascontiguousarray(v).ctypes.data_as(ctypes.POINTER(ctypes.c_double))
              for v in xy])
        out = np.empty((2, simd.LANES))
        res = (ctypes.POINTER(ctypes.c_double) * 2)(
            *[o.ctypes.data_as(ctypes.POINTER(ctypes.c_double)) for o in out])
        kernel(args, res)
        want = np.array([np.array(fun(*xy[:, s])).ravel() for s in range(simd.LANES)]).T
        np.testing.assert_array_equal(out, want)


@needs_cc
def test_a_refused_native_flag_means_the_scalar_build(monkeypatch):
    monkeypatch.setattr(simd, "NATIVE_OPT", simd.NATIVE_OPT + " -fno-such-flag-sepcasadi")
    assert simd.native_opt(find_compiler()) == simd.SCALAR_OPT


def test_the_rewriter_refuses_what_it_does_not_know():
    x = ca.SX.sym("x")
    with pytest.raises(Exception, match="no lane form"):
        simd.lane_kernel(ca.Function("odd", [x], [ca.erfinv(x)]), "odd_lanes")


@pytest.fixture(scope="module")
def dispersed():
    if find_compiler() is None:
        pytest.skip("no C compiler")
    problem = load_problem(PROBLEMS / "paper_4deg.yaml")
    ev = sample_evaluator(problem, "test", "rk4")
    P = np.tile(ev.model.params.nominal(), (N, 1))
    P[:, list(ev.plan.indices)] = ev.plan.samples(problem.dispersions.seed, 0, N)
    return ev, P


def _args(ev):
    b = ev.runner.batch
    return ev.model, b.grid, b.light, b.heavy, b.heavy_at, b.keep


def _scalar_casadi(ev, P):
    from sepcasadi.runtime.batch_rk import rk_batch

    return rk_batch(*_args(ev)).run(P)


@pytest.mark.slow
def test_lane_trajectories_are_the_casadi_map_on_dispersed_samples(dispersed):
    ev, P = dispersed
    lanes = lane_batch(*_args(ev))
    want = _scalar_casadi(ev, P)
    got = lanes.run(P)
    for g, w in zip(got, want, strict=True):
        assert g.shape == w.shape
        np.testing.assert_allclose(g, w, rtol=TOL, atol=TOL)
    assert ev.runner.settings.as_dict()["kernels"].endswith(f"({lanes.opt})")


@pytest.mark.slow
def test_forced_scalar_fallback_gives_the_same_answers(dispersed, monkeypatch):
    ev, P = dispersed
    native = lane_batch(*_args(ev)).run(P)
    monkeypatch.setattr(simd, "NATIVE_OPT", simd.NATIVE_OPT + " -fno-such-flag-sepcasadi")
    fallback = lane_batch(*_args(ev))
    assert fallback.opt == simd.SCALAR_OPT and not fallback.simd
    two = lane_batch(*_args(ev), parallel=2)
    for a, b, c in zip(fallback.run(P), native, two.run(P), strict=True):
        np.testing.assert_allclose(a, b, rtol=TOL, atol=TOL)
        np.testing.assert_array_equal(a, c)
    # the study's runner falls back to CasADi's map, with the same metric
    runner = fast_runner(ev.model, ev.problem.simulation)
    assert runner.settings.as_dict()["kernels"] == "casadi map"
    got, want = runner.chunk(P), ev.runner.chunk(P)
    assert "simd" in ev.runner.settings.as_dict()["kernels"]
    for key in ("clearance", "t_clearance", "t_release", "t_clear", "t_contact"):
        np.testing.assert_allclose(getattr(got, key), getattr(want, key), rtol=TOL, atol=TOL,
                                   equal_nan=True)
    np.testing.assert_array_equal(got.collision, want.collision)
    assert got.parts == want.parts
