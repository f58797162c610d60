"""Benchmark: Monte Carlo trajectories per second on this machine, at a measured accuracy.

How to run (from the repository root; the first run compiles the paper
model's C, about 1.5 min, cached by ``sepcasadi.runtime.compiler``)::

    python benchmarks/bench_monte_carlo.py           # ~8 min; writes results/monte_carlo.json
    python benchmarks/bench_monte_carlo.py --quick   # ~1 min: fewer samples, no n scaling, no Dask
    python benchmarks/bench_monte_carlo.py --scale 1000 10000 100000 --scale-compiled 1000 10000
    python benchmarks/bench_monte_carlo.py --defaults  # ~2 min: the study's defaults only,
                                                       # writes results/monte_carlo_defaults.json

What it measures, all in one run on ``problems/paper_4deg.yaml`` with its
``dispersions`` (the same samples for every method):

1. rate, per method (trajectories/s of wall time, and of process CPU time:
   the machine is shared, CPU time is the steadier number):
   - ``accurate``: ``runtime.simulate`` (problem tolerances 1e-10, every
     output on the VM) + ``hazard_metric``: the reference;
   - ``vm``: the study's batch runner on CasADi's VM (only the metric's
     rows, rtol 1e-8);
   - ``compiled``: the CVODES batch runner on compiled C (one sample at a time);
   - ``rk4``: the study's default for long runs (``studies.monte_carlo_fast``):
     a chunk of 256 samples per compiled call, fixed-step RK4, vectorised
     refinement; ``rk4 2 threads``: its map on CasADi's thread map;
   - ``mapped``: one CasADi Function per chunk, ``F.map(m)`` over samples,
     integrator + compiled rows + the grid hazard Function: no Python per
     sample, but the grid form of the metric (no refinement between output
     times; its error is measured);
   - ``numpy+scipy``: ``solve_ivp`` DOP853 at 1e-8 on the independent numpy
     right-hand side (``benchmarks/numpy_model.py``), the integration only (no
     clearance exists in numpy): a lower bound on that loop's cost;
2. accuracy of each fast method: the largest difference of a sample's
   minimum clearance (per strap-on) from ``accurate``; for ``rk4`` over 240
   samples also the event times, collision flags and parts, against the
   accurate path and against it on the accuracy check's 5x finer output grid
   (``studies.monte_carlo_check``: the 5 ms grid misplaces one deep-penetration
   minimum by 3.4 mm);
3. scaling: ``run_monte_carlo`` with the rk4 backend for each n of
   ``--scale`` and the compiled one for ``--scale-compiled`` (time linear in
   n?); rk4 run locally, then on a Dask LocalCluster of 1 and 2 workers, with
   whether the per-sample results are identical to the local run;
   strap-on counts 2, 4, 6 (the paper's windward/leeward pair plus copies at
   other azimuths, VM batch runner: no compile per variant).

``--defaults``: what ``sepcasadi monte-carlo`` does by default, side by side
in one run, paired (each pair run back to back, the order alternated):
``auto`` at n = 1000 with the kernels cached (rk4) against the VM path that
``auto`` took before at n < 2000; ``--workers 2`` (threads in this
process, the new local default) against one worker and against the same
two workers on a Dask LocalCluster (``--scheduler``, the old path); the
ratios and whether the per-sample results are identical.
"""

from __future__ import annotations

import argparse
import copy
import json
import math
import os
import sys
import time
from pathlib import Path

import casadi as ca
import numpy as np
from scipy.integrate import solve_ivp

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "benchmarks"))
sys.path.insert(0, str(ROOT))  # this checkout's package, not an installed one

from numpy_model import NumpyModel  # noqa: E402

from sepcasadi.problem.loader import load_problem, read_with_base, validate  # noqa: E402
from sepcasadi.runtime.hazard import HazardEvaluator, hazard_metric  # noqa: E402
from sepcasadi.runtime.hazard_grid import hazard_function  # noqa: E402
from sepcasadi.runtime.simulate import make_integrator, simulate  # noqa: E402
from sepcasadi.studies.monte_carlo import MonteCarloOptions, run_monte_carlo  # noqa: E402
from sepcasadi.studies.monte_carlo_check import reference_simulation  # noqa: E402
from sepcasadi.studies.monte_carlo_eval import SampleEvaluator, sample_evaluator  # noqa: E402
from sepcasadi.studies.monte_carlo_fast import RK4_CHUNK, fast_runner  # noqa: E402

PROBLEM = ROOT / "problems" / "paper_4deg.yaml"
# copies at other azimuths need a free body defined at any azimuth: the geometric estimate
# (the inferred two-column fit is tied to the pitch plane, where Table 1 was measured)
ESTIMATE = PROBLEM.with_name("paper_4deg_estimate.yaml")
OUT = ROOT / "benchmarks" / "results" / "monte_carlo.json"
TARGET = 5000.0  # trajectories/s, issue 13


def _timed(fn) -> tuple[object, float, float]:
    w, c = time.perf_counter(), time.process_time()
    out = fn()
    return out, time.perf_counter() - w, time.process_time() - c


def _rate(n: int, wall: float, cpu: float) -> dict:
    return {"n": n, "wall_s": wall, "cpu_s": cpu, "per_s_wall": n / wall, "per_s_cpu": n / cpu}


def _params(ev, values: np.ndarray) -> np.ndarray:
    P = np.tile(ev.model.params.nominal(), (len(values), 1))
    P[:, list(ev.plan.indices)] = values
    return P


def accurate(ev, P: np.ndarray, dense: bool = False) -> list:
    """The accurate path's hazard metric per sample (the reference); ``dense``: on the
    accuracy check's finer output grid (``monte_carlo_check.reference_simulation``)."""
    sim = reference_simulation(ev.problem.simulation) if dense else ev.problem.simulation
    integ = make_integrator(ev.model, sim)
    hz = HazardEvaluator.of(ev.model, sim.n_output)
    return [hazard_metric(simulate(ev.model, p, sim, integ), hz) for p in P]


def _field(metrics: list, key: str) -> np.ndarray:
    return np.array([[np.nan if getattr(b, key) is None else getattr(b, key) for b in h.bodies]
                     for h in metrics])


def rk4(ev, values: np.ndarray, chunk: int = RK4_CHUNK):
    """The rk4 backend over ``values`` in chunks -> the runner's ChunkMetric pieces merged."""
    parts = [ev.evaluate(np.arange(a, min(a + chunk, len(values))), values[a:a + chunk])
             for a in range(0, len(values), chunk)]
    return {k: np.concatenate([getattr(c, k) for c in parts])
            for k in ("clearance", "t_clearance", "t_contact", "collision")}, \
        tuple(p for c in parts for p in c.parts)


def rk4_accuracy(ev, values: np.ndarray, ref: list) -> dict:
    """rk4 against the accurate path, per sample and strap-on, and its event times."""
    got, parts = rk4(ev, values)
    P = _params(ev, values)
    metric = ev.runner.chunk(P)
    want = _field(ref, "min_clearance_m")
    clear = want > 0
    d = np.abs(got["clearance"] - want)
    ref_parts = np.array([["/".join(b.parts) for b in h.bodies] for h in ref])
    out = {"samples": len(values), "strapons_clear": int(clear.sum()),
           "max_clearance_diff_m": float(d.max()),
           "max_clearance_diff_clear_m": float(d[clear].max()) if clear.any() else None,
           "collision_flag_mismatches": int((got["collision"] != _field(
               ref, "collision").astype(bool)).sum()),
           "parts_mismatches_clear": int((np.array(parts) != ref_parts)[clear].sum()),
           "redone_on_cvodes": int(ev.runner.redo(metric).sum())}
    for key, mine in (("t_release_s", metric.t_release), ("t_clear_s", metric.t_clear),
                      ("t_first_contact_s", got["t_contact"]),
                      ("t_min_clearance_s", got["t_clearance"])):
        w = _field(ref, key)
        out[f"max_{key}_diff"] = float(np.nanmax(np.abs(mine - w)))
        out[f"{key}_none_mismatches"] = int((np.isnan(mine) != np.isnan(w)).sum())
    return out


def batch(ev, P: np.ndarray) -> np.ndarray:
    return np.array([[b.min_clearance_m for b in ev.runner.metric(p).bodies] for p in P])


def mapped_function(ev, m: int) -> ca.Function:
    """``P (n_p, m) -> grid min clearance (n_strapons, m)``: one Function, mapped over samples."""
    r, model = ev.runner, ev.model
    n_p = model.f.size1_in(2)
    p = ca.MX.sym("p", n_p)
    x0 = model.x0(p)
    xf = r.integrator(x0=x0, p=ca.vertcat(p, r.grid[-1]))["xf"]
    Y = r.outputs(ca.DM(r.grid).T, ca.horzcat(x0, xf), p)
    hf, n = hazard_function(len(r.grid)), len(r.grid)
    out = []
    for lay in r.hazard.layout:
        s = Y[lay["s"], :].T if lay["s"] is not None else ca.MX.zeros(n)
        out.append(hf(t=ca.DM(r.grid), c=Y[lay["c"], :].T, s=s, m=Y[lay["m"], :].T)[
            "min_clearance"])
    return ca.Function("mc_chunk", [p], [ca.vertcat(*out)]).map(m)


def numpy_loop(ev, P: np.ndarray) -> None:
    for p in P:
        nm = NumpyModel.from_model(ev.problem, ev.model, p)
        sol = solve_ivp(nm.rhs, (0.0, ev.problem.simulation.t_final), nm.x0(), method="DOP853",
                        t_eval=ev.runner.grid, rtol=1e-8, atol=1e-8)
        if sol.status != 0:
            raise RuntimeError(sol.message)


def methods(n: int, n_ref: int, n_acc: int) -> dict:
    problem = load_problem(PROBLEM)
    res: dict = {}
    ev_c = sample_evaluator(problem, "bench", "compiled")
    ev_v = sample_evaluator(problem, "bench", "vm")
    ev_r = sample_evaluator(problem, "bench", "rk4")
    ev_r2 = SampleEvaluator(ev_r.model, ev_r.plan, problem,
                            fast_runner(ev_r.model, problem.simulation, threads=2), ev_r.fallback)
    values = ev_c.plan.samples(problem.dispersions.seed, 0, max(n, n_acc))
    P = _params(ev_c, values)
    ref_all, w, c = _timed(lambda: accurate(ev_v, P[:n_acc]))
    res["accurate"] = _rate(n_acc, w, c)
    ref = np.array(_field(ref_all, "min_clearance_m"))[:n_ref]
    for name, ev, k in (("vm", ev_v, n_ref), ("compiled", ev_c, n)):
        got, w, c = _timed(lambda ev=ev, k=k: batch(ev, P[:k]))
        res[name] = {**_rate(k, w, c),
                     "max_clearance_diff_m": float(np.abs(got[:n_ref] - ref).max())}
    for name, ev in (("rk4", ev_r), ("rk4 2 threads", ev_r2)):
        rk4(ev, values[:RK4_CHUNK])  # warm: the maps of a chunk size are built once
        (got, _), w, c = _timed(lambda ev=ev: rk4(ev, values[:n]))
        res[name] = {**_rate(n, w, c), "max_clearance_diff_m": float(
            np.abs(got["clearance"][:n_ref] - ref).max())}
    res["rk4"]["accuracy"] = rk4_accuracy(ev_r, values[:n_acc], ref_all)
    dense = accurate(ev_v, P[:n_acc], dense=True)
    res["rk4"]["accuracy_dense_reference"] = rk4_accuracy(ev_r, values[:n_acc], dense)
    d = np.abs(_field(ref_all, "min_clearance_m") - _field(dense, "min_clearance_m"))
    res["accurate"]["max_clearance_diff_from_dense_m"] = float(d.max())
    chunk = 50
    F = mapped_function(ev_c, chunk)
    m = (n // chunk) * chunk
    got, w, c = _timed(lambda: np.hstack([np.array(F(P[a:a + chunk].T))
                                          for a in range(0, m, chunk)]).T)
    res["mapped"] = {**_rate(m, w, c), "max_clearance_diff_m": float(
        np.abs(got[:n_ref] - ref).max()), "note": "grid metric, no refinement"}
    _, w, c = _timed(lambda: numpy_loop(ev_v, P[:n_ref]))
    res["numpy+scipy"] = {**_rate(n_ref, w, c), "note": "integration only, no clearance"}
    return res


def study_rate(problem, n: int, workers: int = 1, backend: str = "compiled",
               keep: list | None = None, scheduler: str | None = None) -> dict:
    opts = MonteCarloOptions(n=n, workers=workers, backend=backend, check=0, importance=0,
                             scheduler=scheduler)
    r, w, c = _timed(lambda: run_monte_carlo(problem, opts))
    if keep is not None:
        keep.append(r)
    return {"n": n, "workers": workers, "backend": backend, "wall_s": w, "cpu_s_main": c,
            "per_s_wall": r.trajectories_per_s, "collisions": r.stats.collisions}


def dask_check(problem, n: int, backend: str) -> list:
    """Local run; an existing 1-worker LocalCluster (``--scheduler``); ``--workers 2``
    (the study starts its LocalCluster): rates, and identical per-sample results?"""
    from dask.distributed import LocalCluster

    runs: list = []
    rows = [study_rate(problem, n, 1, backend, runs)]
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster:
        rows.append(study_rate(problem, n, 1, backend, runs, cluster.scheduler_address))
    rows.append(study_rate(problem, n, 2, backend, runs))
    for row, where in zip(rows, ("local", "dask scheduler, 1 worker",
                                 "--workers 2 (threads in this process)"),
                          strict=True):
        row["where"] = where
    for row, r in zip(rows, runs, strict=True):
        row["identical_to_local"] = bool(
            np.array_equal(r.clearance_by_strapon, runs[0].clearance_by_strapon,
                           equal_nan=True) and r.parts == runs[0].parts)
    return rows


def _paired(problem, a: dict, b: dict, n: int, repeats: int) -> dict:
    """``run_monte_carlo`` with options ``a`` and ``b``, alternated ``repeats`` times:
    median wall times, their ratio b / a, identical per-sample results?"""
    walls: dict[str, list[float]] = {"a": [], "b": []}
    cpus: dict[str, list[float]] = {"a": [], "b": []}
    last: dict = {}
    for k in range(repeats):
        for key in (("a", "b") if k % 2 == 0 else ("b", "a")):
            opts = MonteCarloOptions(n=n, check=0, importance=0, **(a if key == "a" else b))
            last[key], w, c = _timed(lambda opts=opts: run_monte_carlo(problem, opts))
            walls[key].append(w)
            cpus[key].append(c)
    med = {k: float(np.median(v)) for k, v in walls.items()}
    return {"a": {**a, "backend_used": last["a"].backend, "execution": last["a"].execution,
                  "wall_s": walls["a"], "cpu_s_main": cpus["a"], "median_s": med["a"]},
            "b": {**b, "backend_used": last["b"].backend, "execution": last["b"].execution,
                  "wall_s": walls["b"], "cpu_s_main": cpus["b"], "median_s": med["b"]},
            "n": n, "ratio_b_over_a": med["b"] / med["a"],
            "identical": bool(np.array_equal(last["a"].clearance_by_strapon,
                                             last["b"].clearance_by_strapon, equal_nan=True))}


def defaults_check(problem, repeats: int = 3) -> dict:
    """The study's defaults against the paths they replace (module docstring)."""
    from dask.distributed import LocalCluster

    run_monte_carlo(problem, MonteCarloOptions(n=8, backend="rk4", check=0, importance=0))
    out = {"auto_small_n": _paired(problem, {"backend": "vm"}, {"backend": "auto"}, 1000,
                                   repeats),
           "threads_vs_one": _paired(problem, {"backend": "rk4"},
                                     {"backend": "rk4", "workers": 2}, 4096, repeats)}
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster:
        out["threads_vs_dask"] = _paired(
            problem, {"backend": "rk4", "workers": 2, "scheduler": cluster.scheduler_address},
            {"backend": "rk4", "workers": 2}, 4096, repeats)
    return out


def _azimuth_copy(cfg: dict, phi: float) -> dict:
    """The leeward strap-on's data turned about the core axis by ``phi`` (from -z)."""
    c, s = math.cos(phi), math.sin(phi)

    def turn(v: list) -> list:  # rotation about x taking -z to (0, sin phi, -cos phi)
        x, y, z = v
        return [x, c * y - s * z, s * y + c * z]

    out = copy.deepcopy(cfg)
    out["cg_L"], out["outward_C"] = turn(cfg["cg_L"]), turn(cfg["outward_C"])
    for sp in out.get("springs", []):
        sp["core_point_C"] = turn(sp["core_point_C"])
        sp["strapon_point_S"] = turn(sp["strapon_point_S"])
    return out


def strapon_variant(k: int):
    """The paper problem (estimate reading) with ``k`` strap-ons equally spaced (k = 2: its own)."""
    data = read_with_base(ESTIMATE)
    if k == 2:
        return validate(data, ESTIMATE)
    base = data["strapons"]["leeward"]
    data["strapons"] = {f"s{i}": _azimuth_copy(base, 2 * math.pi * i / k) for i in range(k)}
    data["dispersions"]["entries"] = [e for e in data["dispersions"]["entries"]
                                      if not any(".leeward." in p or ".windward." in p
                                                 for p in e["parameters"])]
    return validate(data, ESTIMATE)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--scale", type=int, nargs="*", default=None,
                    help="n of the rk4 study runs (default 1000 10000)")
    ap.add_argument("--scale-compiled", type=int, nargs="*", default=None,
                    help="n of the compiled (CVODES) study runs (default 1000)")
    ap.add_argument("--no-dask", action="store_true", help="skip the Dask check")
    ap.add_argument("--defaults", action="store_true",
                    help="only the study's defaults against what they replace")
    ap.add_argument("--repeats", type=int, default=3, help="pairs per --defaults comparison")
    args = ap.parse_args()
    if args.defaults:
        res = {"machine": "2 cores shared with other sessions", "load_before": os.getloadavg(),
               **defaults_check(load_problem(PROBLEM), args.repeats),
               "load_after": os.getloadavg()}
        path = OUT.with_name("monte_carlo_defaults.json")
        path.write_text(json.dumps(res, indent=1), encoding="utf-8")
        print(json.dumps(res, indent=1))
        return
    quick = args.quick
    scale = args.scale if args.scale is not None else ([] if quick else [1000, 10000])
    scale_c = args.scale_compiled if args.scale_compiled is not None else (
        [] if quick else [1000])
    out: dict = {"target_per_s": TARGET, "machine": "2 cores shared with other sessions",
                 "load_before": os.getloadavg()}
    out["methods"] = methods(256 if quick else 1024, 20 if quick else 50, 40 if quick else 240)
    problem = load_problem(PROBLEM)
    out["scaling_n"] = ([study_rate(problem, n, backend="rk4") for n in scale]
                        + [study_rate(problem, n) for n in scale_c])
    if not (quick or args.no_dask):
        out["dask_workers"] = dask_check(problem, 2048, "rk4")
    out["strapons"] = [{"strapons": k, **study_rate(strapon_variant(k), 30 if quick else 60,
                                                    backend="vm")} for k in (2, 4, 6)]
    out["load_after"] = os.getloadavg()
    OUT.parent.mkdir(exist_ok=True)
    OUT.write_text(json.dumps(out, indent=1), encoding="utf-8")
    for name, r in out["methods"].items():
        print(f"{name:14s} {r['per_s_wall']:8.1f}/s wall {r['per_s_cpu']:8.1f}/s cpu  "
              f"{r.get('max_clearance_diff_m', '')} {r.get('note', '')}")
    print("rk4 accuracy", out["methods"]["rk4"]["accuracy"])
    print("rk4 accuracy, dense reference", out["methods"]["rk4"]["accuracy_dense_reference"])
    for key in ("scaling_n", "dask_workers", "strapons"):
        for r in out.get(key, []):
            print(key, r)


if __name__ == "__main__":
    main()
