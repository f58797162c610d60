"""What culling the clearances with the axis bound would give ``simulate`` (issue 18, lever 2).

Not shipped for ``simulate``: it returns, and the CLI writes to
``trajectory.csv``, every clearance history exactly, so the exact 41-station
clearance is needed at every time anyway (deferring it to first use would
only move the cost, and the baseline computes the histories). What culling
saves is measured here on the same trajectory, side by side:

- the outputs without the clearance rows (a map of the other rows,
  compiled like the output map);
- the bound of :mod:`sepcasadi.model.clearance_bound` for every body pair
  at every time (its own small compiled map);
- the share of (pair, time) where the exact clearance would still be
  needed: the bound within ``REFINE_WITHIN`` of the lowest exact sample or
  within ``DIP_WITHIN`` of contact, with both neighbours (over the whole run,
  a superset of the hazard interval's).

Estimate: outputs without clearances + bound + share x (all outputs - outputs
without clearances).
"""

from __future__ import annotations

import statistics
import time

import casadi as ca
import numpy as np

from sepcasadi import names
from sepcasadi.model.clearance import SurfaceParams
from sepcasadi.model.clearance_bound import clearance_bound
from sepcasadi.model.rigid_body import BodyState
from sepcasadi.runtime.compiled import _dump, require_compiler
from sepcasadi.runtime.compiler import FAST_OPT, LARGE_OPT, cached_library
from sepcasadi.runtime.hazard_refine import DIP_WITHIN, REFINE_WITHIN
from sepcasadi.runtime.simulate import Simulator


def _surface(s) -> SurfaceParams:
    return SurfaceParams(s.x_aft, s.x_nose, s.radius, s.nose_length, s.aft_length, s.r_aft)


def _pairs(model) -> list[tuple[str, str]]:
    straps = list(model.strapon_names)
    return [(s, "core") for s in straps] + [
        (a, b) for i, a in enumerate(straps) for b in straps[i + 1:]]


def _bound_map(problem, model, n: int) -> ca.Function:
    """``X (nx, n) -> bounds (n_pairs, n)`` loaded from compiled C."""
    x = ca.SX.sym("x", model.f.size1_in(1))

    def body(name: str) -> BodyState:
        k = model.states.index(f"{name}.x_L")
        return BodyState.from_vector(x[k:k + 13])

    surf = {"core": _surface(problem.core.surface),
            **{s: _surface(problem.strapons[s].surface) for s in model.strapon_names}}
    point = ca.Function("bound_point", [x], [ca.vertcat(*[
        clearance_bound(body(a), surf[a], body(b), surf[b]) for a, b in _pairs(model)])])
    X = ca.MX.sym("X", x.numel(), n)
    fun = ca.Function("bound_map", [X], [point.map(n)(X)])
    lib, _ = cached_library(require_compiler(), "bench_bound_map",
                            {"bound_map.c": (_dump([fun], "bound_map.c"), FAST_OPT)})
    return ca.external("bound_map", str(lib))


def _rest_map(model, rows: list[int], n: int) -> ca.Function:
    """The outputs without the clearance rows on ``n`` times, compiled C."""
    nx, n_p = model.f.size1_in(1), model.f.size1_in(2)
    t, x, p = ca.SX.sym("t"), ca.SX.sym("x", nx), ca.SX.sym("p", n_p)
    point = ca.Function("rest_point", [t, x, p], [ca.cse(model.outputs(t, x, p)[rows])])
    T, X, P = ca.MX.sym("t", 1, n), ca.MX.sym("x", nx, n), ca.MX.sym("p", n_p)
    fun = ca.Function("rest_map", [T, X, P], [point.map("m", "serial", n, [2], [])(T, X, P)])
    lib, _ = cached_library(require_compiler(), "bench_rest_map",
                            {"rest_map.c": (_dump([fun], "rest_map.c"), LARGE_OPT)})
    return ca.external("rest_map", str(lib))


def culling_estimate(problem, sim: Simulator, p: np.ndarray, rounds: int) -> dict:
    """Measured parts of the estimate (module docstring), medians in microseconds."""
    model, b = sim.model, sim.buffers
    traj = sim(p)
    n = len(traj.t)
    rows = [i for i, k in enumerate(model.output_table.names) if "clearance" not in k]
    bound, rest = _bound_map(problem, model, n), _rest_map(model, rows, n)
    pairs = _pairs(model)
    out_b, out_r = np.zeros((n, len(pairs))), np.zeros((n, len(rows)))
    bb = b._bind(bound, {0: b.X}, {0: out_b})
    br = b._bind(rest, {0: b.t, 1: b.X, 2: b.p}, {0: out_r})
    b.p[:] = p
    b._eval(b._x0, "x0")
    b._eval(b._integ, "integrator")
    b._eval(bb, "bound")
    b._eval(br, "rest")
    if not np.array_equal(out_r, traj.y[:, rows]):
        raise RuntimeError("the outputs without clearances differ from the output map's")
    exact = np.array([traj[names.clearance(a) if c == "core" else names.clearance(a, c)]
                      for a, c in pairs])
    bnd = out_b.T
    if np.any(bnd > exact):
        raise RuntimeError("the bound is above the exact clearance")
    need = (bnd <= exact.min(axis=1, keepdims=True) + REFINE_WITHIN) | (bnd <= DIP_WITHIN)
    need[:, 1:] |= need[:, :-1].copy()
    need[:, :-1] |= need[:, 1:].copy()
    fns = {"all outputs": lambda: b._eval(b._outputs, "outputs"),
           "outputs without clearances": lambda: b._eval(br, "rest"),
           "bound, every pair and time": lambda: b._eval(bb, "bound")}
    times: dict[str, list[float]] = {k: [] for k in fns}
    for _ in range(max(rounds, 5) * 4):
        for k, f in fns.items():
            for _ in range(5):
                t0 = time.perf_counter()
                f()
                times[k].append(time.perf_counter() - t0)
    med = {k: statistics.median(v) * 1e6 for k, v in times.items()}
    share = float(need.mean())
    est = (med["outputs without clearances"] + med["bound, every pair and time"]
           + share * (med["all outputs"] - med["outputs without clearances"]))
    return {"phases_us": {k: round(v, 1) for k, v in med.items()},
            "exact_share": round(share, 4),
            "median_slack_m": round(float(np.median(exact - bnd)), 4),
            "estimated_culled_outputs_us": round(est, 1),
            "shipped": False}
