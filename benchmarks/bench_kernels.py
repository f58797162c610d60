"""Benchmark (issue 18): compile flags and lane (SIMD) kernels, before and after in one run.

How to run (from the repository root; builds its "before" libraries into
``benchmarks/build/`` once, a few minutes, and the package's own through its
cache)::

    python benchmarks/bench_kernels.py              # writes results/kernels.json
    python benchmarks/bench_kernels.py --samples 32 --rounds 3

What it measures on ``problems/paper_4deg.yaml`` and its dispersions (the
same samples and inputs for both sides of each ratio, rounds interleaved,
medians of wall and process CPU time; the machine is shared, its load is
recorded before and after):

1. flags (lever 1): the RK4 chunk of the Monte Carlo ``rk4`` backend
   (``runtime.batch_rk``: CasADi's map of the generated trajectory) and the
   output map of ``simulate`` (every output at the 301 output times), each
   compiled from CasADi's C twice: *before* ``-fPIC -std=c99
   -ffp-contract=off`` (helpers through the PLT) with the C library's
   fmin/fmax in the chunk and ``-O1`` for the output map, *after* the
   package's flags (``-fno-semantic-interposition``) and sources
   (``inline_min_max``; the output map at ``-O2``). The largest difference
   of the results is reported (expected 0);
2. lanes (lever 4): the same RK4 chunk by ``runtime.batch_simd`` (lane
   kernels, 8 samples per call) in its native build and its scalar
   fallback, against the chunk of 1 (after);
3. the ``rk4`` backend's chunk end to end (``FastRunner.chunk``: the
   integration, then the numpy/compiled refinement) with and without lanes.
"""

from __future__ import annotations

import argparse
import dataclasses
import hashlib
import json
import os
import statistics
import time
from pathlib import Path

import casadi as ca
import numpy as np

from sepcasadi.model.build import build_model
from sepcasadi.problem.loader import load_problem
from sepcasadi.runtime import compiled as rc
from sepcasadi.runtime.batch_rk import call_columns, compiled, trajectory_function
from sepcasadi.runtime.batch_simd import lane_batch
from sepcasadi.runtime.compiler import BASE_FLAGS, Compiler, compile_shared, find_compiler
from sepcasadi.runtime.simd import SCALAR_OPT
from sepcasadi.runtime.simulate import simulate
from sepcasadi.studies.monte_carlo_eval import sample_evaluator
from sepcasadi.studies.monte_carlo_fast import fast_runner

ROOT = Path(__file__).resolve().parents[1]
PROBLEM = ROOT / "problems" / "paper_4deg.yaml"
BUILD = ROOT / "benchmarks" / "build" / "kernels"
OUT = ROOT / "benchmarks" / "results" / "kernels.json"
OLD_FLAGS = ("-fPIC", "-std=c99", "-ffp-contract=off")  # before issue 18


@dataclasses.dataclass(frozen=True)
class _Flagged(Compiler):
    """A compiler with other base flags than the package's."""

    base: tuple[str, ...] = BASE_FLAGS

    def flags(self, opt: str) -> list[str]:
        return [*opt.split(), *self.base]


def _build(name: str, text: str, opt: str, base: tuple[str, ...]) -> str:
    """A library of ``text`` in BUILD (rebuilt only if text or flags change)."""
    cc = find_compiler()
    key = hashlib.sha256(f"{cc.version}\n{opt}\n{base}\n{text}".encode()).hexdigest()[:16]
    lib = BUILD / f"{name}-{key}.so"
    if not lib.exists():
        BUILD.mkdir(parents=True, exist_ok=True)
        src = BUILD / f"{name}-{key}.c"
        src.write_text(text)
        t0 = time.perf_counter()
        compile_shared(_Flagged(cc.name, cc.path, cc.version, base), {src: opt}, lib)
        print(f"  built {lib.name} in {time.perf_counter() - t0:.0f} s", flush=True)
    return str(lib)


def _dump(fun: ca.Function, name: str) -> str:
    gen = ca.CodeGenerator(f"{name}.c")
    gen.add(fun)
    return gen.dump()


def _timed(pairs: dict, rounds: int) -> dict:
    """Interleaved rounds of each callable; median wall and CPU seconds per call."""
    wall: dict = {k: [] for k in pairs}
    cpu: dict = {k: [] for k in pairs}
    for _ in range(rounds):
        for k, fn in pairs.items():
            w0, c0 = time.perf_counter(), time.process_time()
            fn()
            wall[k].append(time.perf_counter() - w0)
            cpu[k].append(time.process_time() - c0)
    return {k: {"wall_s": statistics.median(wall[k]), "cpu_s": statistics.median(cpu[k])}
            for k in pairs}


def _ratios(t: dict, base: str) -> dict:
    return {k: {**v, "speedup_wall": t[base]["wall_s"] / v["wall_s"],
                "speedup_cpu": t[base]["cpu_s"] / v["cpu_s"]} for k, v in t.items()}


def _diff(a: list, b: list) -> float:
    return float(max(np.nanmax(np.abs(np.asarray(x) - np.asarray(y))) for x, y in zip(a, b,
                                                                                    strict=True)))


def flags_and_lanes(samples: int, rounds: int) -> dict:
    problem = load_problem(PROBLEM)
    ev = sample_evaluator(problem, "bench", "rk4")
    model, b = ev.model, ev.runner.batch
    P = np.tile(model.params.nominal(), (samples, 1))
    P[:, list(ev.plan.indices)] = ev.plan.samples(problem.dispersions.seed, 0, samples)
    # 1. flags: the RK4 chunk
    traj = trajectory_function(model, b.grid, b.light, b.heavy, b.heavy_at, b.keep)
    text = _dump(traj, "bench_traj")
    before = ca.external(traj.name(), _build("traj_before", text, rc.FAST_OPT, OLD_FLAGS))
    after = compiled(traj, "rk_traj")  # the package's build (cached): flags after
    mb, ma = before.map(samples), after.map(samples)
    lanes = lane_batch(model, b.grid, b.light, b.heavy, b.heavy_at, b.keep)
    scalar = lane_batch(model, b.grid, b.light, b.heavy, b.heavy_at, b.keep, opt=SCALAR_OPT)
    runs = {"casadi map, flags before": lambda: call_columns(mb, [P]),
            "casadi map, flags after": lambda: call_columns(ma, [P]),
            f"lanes native ({lanes.opt})": lambda: lanes.run(P),
            f"lanes scalar fallback ({scalar.opt})": lambda: scalar.run(P)}
    results = {k: fn() for k, fn in runs.items()}
    ref = results["casadi map, flags after"]
    t = _ratios(_timed(runs, rounds), "casadi map, flags before")
    for k, v in t.items():
        got = results[k]
        if k.startswith("lanes"):  # same arrays, RKBatch layout
            got = [g.reshape(r.shape) if g.size == r.size else g for g, r in zip(
                [got[0], got[1], got[2].transpose(0, 2, 1), got[3].transpose(0, 2, 1)], ref,
                strict=True)]
        v["max_abs_diff_vs_after"] = _diff(got, ref)
        v["per_sample_ms_wall"] = 1e3 * v["wall_s"] / samples
    chunk = {"samples": samples, "grid_points": len(b.grid), "heavy_points": len(b.heavy_at),
             "methods": t, "speedup_lanes_vs_map_after_wall":
             t["casadi map, flags after"]["wall_s"] / t[f"lanes native ({lanes.opt})"]["wall_s"]}
    # 1. flags: the output map of simulate
    sim = problem.simulation
    model_full = build_model(problem)
    tr = simulate(model_full, model_full.params.nominal(),
                  sim.model_copy(update={"compiled": False}))
    omap = rc.output_map_function(model_full, len(tr.t))
    otext = rc._dump([omap], "output_map.c")
    ob = ca.external(omap.name(), _build("omap_before", rc.inline_min_max(otext),
                                         rc.LARGE_OPT, OLD_FLAGS))
    oa = ca.external(omap.name(), _build("omap_after", rc.inline_min_max(otext),
                                         rc.FAST_OPT, BASE_FLAGS))
    args = [tr.t, tr.x, tr.p]
    oruns = {"before (-O1, old flags)": lambda: call_columns(ob, args),
             "after (-O2, -fno-semantic-interposition)": lambda: call_columns(oa, args)}
    ot = _ratios(_timed(oruns, rounds * 4), "before (-O1, old flags)")
    ot["after (-O2, -fno-semantic-interposition)"]["max_abs_diff_vs_before"] = _diff(
        call_columns(oa, args), call_columns(ob, args))
    # 3. the backend's chunk end to end
    r_map = fast_runner(model, sim, lanes=False)
    r_lanes = ev.runner
    ct = _ratios(_timed({"rk4 chunk, casadi map": lambda: r_map.chunk(P),
                         "rk4 chunk, lanes": lambda: r_lanes.chunk(P)}, rounds),
                 "rk4 chunk, casadi map")
    c_map, c_lanes = r_map.chunk(P), r_lanes.chunk(P)
    ct["rk4 chunk, lanes"]["max_clearance_diff_m"] = float(np.nanmax(np.abs(
        c_map.clearance - c_lanes.clearance)))
    ct["rk4 chunk, lanes"]["kernels"] = r_lanes.settings.as_dict()["kernels"]
    return {"rk4_chunk_integration": chunk, "output_map_301": ot, "rk4_chunk_end_to_end": ct}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=64)
    ap.add_argument("--rounds", type=int, default=5)
    args = ap.parse_args()
    out: dict = {"machine": "2 cores shared with other sessions", "cpu_count": os.cpu_count(),
                 "load_before": os.getloadavg()}
    out.update(flags_and_lanes(args.samples, args.rounds))
    out["load_after"] = os.getloadavg()
    OUT.parent.mkdir(exist_ok=True)
    OUT.write_text(json.dumps(out, indent=1), encoding="utf-8")
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
