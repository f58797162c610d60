"""Helpers of ``bench_simulate.py``: the external C library, the tolerance scan, timing."""

from __future__ import annotations

import hashlib
import json
import os
import platform
import subprocess
import time
from pathlib import Path

import casadi as ca
import numpy as np
import scipy

from sepcasadi.runtime.simulate import make_integrator

TOL_GRID = [10.0 ** (-k / 5) for k in range(15, 61)]  # 1e-3 .. 1e-12, 5 a decade


def build_external(s, use_cache: bool, build: Path) -> tuple[ca.Function, dict]:
    """C of the integrator's DAE oracle and its Jacobian, gcc -O3, casadi.external.

    Returns the external DAE Function and the one-off times; the library is
    cached in ``benchmarks/build/`` under the hash of its C source.
    """
    times = {}
    t0 = time.perf_counter()
    vm_sim = s.sim.model_copy(update={"compiled": False})
    oracle = make_integrator(s.model, vm_sim, s.grid).oracle()
    name = "sep_dae"
    dae = ca.Function(name, [oracle.sx_in(i) for i in range(oracle.n_in())],
                      oracle.call([oracle.sx_in(i) for i in range(oracle.n_in())]),
                      oracle.name_in(), oracle.name_out())
    build.mkdir(exist_ok=True)
    cg = ca.CodeGenerator(f"{name}.c", {"with_header": False})
    cg.add(dae)
    cg.add(dae.jacobian())
    source = cg.dump()
    times["codegen_s"] = time.perf_counter() - t0
    digest = hashlib.sha256(source.encode()).hexdigest()[:16]
    lib = build / f"{name}_{digest}.so"
    meta = lib.with_suffix(".json")
    if use_cache and lib.exists() and meta.exists():
        times["gcc_O3_s"] = json.loads(meta.read_text())["gcc_O3_s"]
        times["gcc_cached"] = True
    else:
        c_file = build / f"{name}_{digest}.c"
        c_file.write_text(source)
        t0 = time.perf_counter()
        subprocess.run(["gcc", "-O3", "-shared", "-fPIC", str(c_file), "-o", str(lib)],
                       check=True)
        times["gcc_O3_s"] = time.perf_counter() - t0
        times["gcc_cached"] = False
        meta.write_text(json.dumps({"gcc_O3_s": times["gcc_O3_s"]}))
        c_file.unlink()
    t0 = time.perf_counter()
    ext = ca.external(name, str(lib))
    times["load_s"] = time.perf_counter() - t0
    return ext, times


def find_tolerance(s, m, verbose: bool = False) -> None:
    """Loosest tolerance meeting the target (see module)."""
    def trial(tol: float) -> tuple[bool, dict]:
        run, _ = m.make(tol)
        try:
            err = s.errors(run())
        except RuntimeError:
            return False, {}
        ok = s.meets_target(err)
        if verbose:
            print(f"    {m.name}: tol {tol:.3e} final {err['final_position_m']:.2e} m, "
                  f"clearance {err['clearance_history_m']:.2e} m {'ok' if ok else '-'}")
        return ok, err

    results = [(tol, *trial(tol)) for tol in TOL_GRID]
    chosen = None
    for k in range(len(results) - 1, -1, -1):
        if not results[k][1]:
            break
        chosen = k
    if chosen is None:
        raise RuntimeError(f"{m.name}: the target is not met at {TOL_GRID[-1]:g}")
    tol_ok, _, err_ok = results[chosen]
    m.tol, m.errors = tol_ok, err_ok


def time_methods(methods: list, rounds: int, min_round_s: float) -> None:
    """Interleaved timing: every round runs every method for at least ``min_round_s``."""
    for m in methods:
        m.runner()  # warm-up (first-call allocations, page faults)
    for _ in range(rounds):
        for m in methods:
            start = time.perf_counter()
            while True:
                t0 = time.perf_counter()
                m.runner()
                t1 = time.perf_counter()
                m.times_s.append(t1 - t0)
                if t1 - start >= min_round_s:
                    break


def machine() -> dict:
    """What the numbers were measured on."""
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {"cpu": cpu, "cores": os.cpu_count(), "python": platform.python_version(),
            "numpy": np.__version__, "scipy": scipy.__version__, "casadi": ca.__version__,
            "load_average_at_start": os.getloadavg()[0]}
