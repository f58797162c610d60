"""End to end: one ``simulate`` (trajectory and every output on the grid) against numpy + scipy.

Part of ``bench_simulate.py`` (it needs that script's methods, already at
equal accuracy). The same work on both sides: the trajectory on the 301-time
output grid AND the clearance histories on it.

- Baseline: scipy ``solve_ivp`` (RK45, DOP853) on the numpy right-hand side,
  then ``numpy_model.ClearancesNp`` (every strap-on's clearance to the core
  and to the other strap-ons, vectorised over time; checked here against the
  CasADi clearances, and in ``tests/physics/test_baseline_clearance.py``).
  Its tolerance is the integration-only row's (same accuracy).
- Ours: :func:`sepcasadi.runtime.simulate.make_simulator` called on ``p``
  (what a loop over parameters pays; the build, compile and cache lookup are
  one-off costs, reported apart), CVODES Adams/functional at its row's
  tolerance, compiled C and CasADi's VM; and with ``simulation.integrator:
  dopri5`` (Dormand-Prince 5(4) in generated C, at its own row's
  tolerance). It computes all 65 outputs, not only the clearances (more
  work than the baseline).

Per phase (median, microseconds): ours x0(p), integration, outputs, and the
copies into the returned Trajectory; the baseline's integration and
clearances.
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable

import numpy as np
from culling_estimate import culling_estimate
from numpy_model import ClearancesNp

from sepcasadi import names
from sepcasadi.runtime.simulate import Simulator, make_simulator

BASELINES = ("scipy RK45, numpy rhs", "scipy DOP853, numpy rhs")
OURS = "CVODES Adams/functional, simulation.compiled"
OURS_VM = "CVODES Adams/functional, CasADi VM"
DOPRI5 = "Dormand-Prince 5(4) in C, simulation.integrator dopri5"


def _check_baseline_clearances(s, clear: ClearancesNp, X: np.ndarray) -> float:
    """Largest difference [m] between the numpy and the CasADi clearance histories."""
    ours = clear(X)
    Y = np.array(s.outputs_map(s.grid, X.T, s.p_dm)).T
    tab = s.model.output_table
    worst = 0.0
    for (a, b), c in ours.items():
        key = names.clearance(a) if b == "core" else names.clearance(a, b)
        worst = max(worst, float(np.abs(c - Y[:, tab.index(key)]).max()))
    if worst > 1e-9:
        raise RuntimeError(f"numpy clearances differ from the model's by {worst:.2e} m")
    return worst


def _simulator(s, tol: float, compiled: bool, integrator: str = "cvodes") -> Simulator:
    sim = s.sim.model_copy(update={"rtol": tol, "atol": tol, "method": "adams",
                                   "compiled": compiled, "integrator": integrator})
    return make_simulator(s.model, sim)


def _our_phases(sim: Simulator, p: np.ndarray) -> dict[str, Callable[[], object]]:
    """The steps of ``Simulator.__call__`` (its private buffers: a benchmark's licence)."""
    b = sim.buffers
    b.p[:] = p
    return {"x0(p)": lambda: b._eval(b._x0, "x0"),
            "integration": lambda: b._eval(b._integ, "integrator"),
            "outputs (65 on 301 times)": lambda: b._eval(b._outputs, "outputs"),
            "whole call": lambda: sim(p)}


def _median_us(fns: dict[str, Callable[[], object]], rounds: int, reps: int) -> dict:
    times: dict[str, list[float]] = {k: [] for k in fns}
    for _ in range(rounds):
        for k, f in fns.items():
            for _ in range(reps):
                t0 = time.perf_counter()
                f()
                times[k].append(time.perf_counter() - t0)
    return {k: statistics.median(v) * 1e6 for k, v in times.items()}


def time_end_to_end(s, by_name: dict, rounds: int) -> dict:
    """Interleaved timing of both sides; prints and returns the table (see module)."""
    clear = ClearancesNp.from_model(s.problem, s.model, s.p)
    runs: dict[str, Callable[[], object]] = {}
    check_m = 0.0
    for name in BASELINES:
        run = by_name[name].runner
        check_m = max(check_m, _check_baseline_clearances(s, clear, run()))
        runs[f"{name.split(',')[0]} + numpy clearances (tol {by_name[name].tol:.2e})"] = (
            lambda r=run: clear(r()))
    sims = {}
    for label, source, compiled, integrator in (
            ("dopri5", DOPRI5, True, "dopri5"), ("compiled", OURS, True, "cvodes"),
            ("VM", OURS_VM, False, "cvodes")):
        if source in by_name:
            sims[label] = _simulator(s, by_name[source].tol, compiled, integrator)
            sims[label](s.p)
            runs[f"simulate end to end, {label} (tol {by_name[source].tol:.2e})"] = (
                lambda f=sims[label]: f(s.p))
    times: dict[str, list[float]] = {k: [] for k in runs}
    for _ in range(max(rounds, 5)):
        for k, f in runs.items():
            for _ in range(3 if "scipy" in k else 30):
                t0 = time.perf_counter()
                f()
                times[k].append(time.perf_counter() - t0)
    med = {k: statistics.median(v) for k, v in times.items()}
    base = next(v for k, v in med.items() if k.startswith("scipy RK45"))
    print("\nend to end (trajectory + clearance histories on the grid; ours: all outputs):")
    for k, v in med.items():
        print(f"  {k:62s} {v * 1e3:9.3f} ms   x{base / v:7.1f} vs RK45 + clearances")
    phases = {}
    base_run = by_name[BASELINES[0]].runner
    X = base_run()
    phases["baseline RK45"] = _median_us({"integration": base_run, "clearances": lambda: clear(X)},
                                         max(rounds, 3), 3)
    for label, sim in sims.items():
        phases[f"ours, {label}"] = _median_us(_our_phases(sim, s.p), max(rounds, 3), 20)
    print("per phase [us]:")
    for who, ph in phases.items():
        print(f"  {who:16s} " + ", ".join(f"{k} {v:,.0f}" for k, v in ph.items()))
    result = {"rows": {k: {"time_ms": round(v * 1e3, 4), "speedup_vs_rk45_plus_clearances":
                           round(base / v, 2)} for k, v in med.items()},
              "phases_us": {who: {k: round(v, 1) for k, v in ph.items()}
                            for who, ph in phases.items()},
              "baseline_clearance_check_m": float(f"{check_m:.3e}")}
    if "dopri5" in sims:
        result["culling_estimate_not_shipped"] = _culling(s, sims["dopri5"], phases, base,
                                                          rounds)
    return result


def _culling(s, sim: Simulator, phases: dict, base_s: float, rounds: int) -> dict:
    """Lever 2 measured (``culling_estimate.py``): what it would give, not what ships."""
    est = culling_estimate(s.problem, sim, s.p, rounds)
    ph = phases["ours, dopri5"]
    whole_us = (ph["whole call"] - ph["outputs (65 on 301 times)"]
                + est["estimated_culled_outputs_us"])
    est["estimated_whole_call_us"] = round(whole_us, 1)
    est["estimated_speedup_vs_rk45_plus_clearances"] = round(base_s * 1e6 / whole_us, 1)
    print("culling (not shipped: simulate returns every clearance history exactly) [us]: "
          + ", ".join(f"{k} {v:,.0f}" for k, v in est["phases_us"].items())
          + f"; exact share {est['exact_share']:.3f}; culled outputs "
            f"{est['estimated_culled_outputs_us']:,.0f}; whole call {whole_us:,.0f} "
            f"(x{est['estimated_speedup_vs_rk45_plus_clearances']})")
    return est
