"""Benchmark: one trajectory of the paper problem, methods compared at equal accuracy.

How to run (from the repository root; takes a few minutes, the first run
about a minute longer while gcc compiles the external right-hand side, which
is then cached in ``benchmarks/build/``)::

    python benchmarks/bench_simulate.py                 # writes benchmarks/results/simulate.json
    python benchmarks/bench_simulate.py --target 1e-7   # another accuracy
    python benchmarks/bench_simulate.py --quick         # fewer repeats, no gcc builds

What it does:

1. Builds the CasADi model of ``problems/paper_4deg.yaml`` and the independent
   numpy model (``benchmarks/numpy_model/``) from the same parameter vector.
2. Reference: scipy DOP853 at rtol = atol = 1e-13 on the numpy right-hand
   side (cross-checked against CVODES at 1e-13 on the CasADi one).
3. For each method, the loosest tolerance (rtol = atol = tol) at which the
   error is within ``--target`` metres of the reference, the error being
   (``--metric``) the final CG positions of all bodies (``final``), the
   clearance histories on the output grid (``history``), or the larger of
   both (``both``, default). Tolerances are scanned at 5 a decade from 1e-3 to
   1e-12 and the one chosen is the loosest from which on every tighter one
   meets the target too: the error of an adaptive method is not monotone in
   its tolerance (CVODES BDF here meets 1e-6 m at 1.6e-9 and misses it at
   1e-9 and 6.3e-10; the steps across the springs' 0.1 mm end-of-contact
   transition dominate the error), and a tolerance that passes by luck is not
   one an analyst can use.
4. Times one trajectory (t = 0 .. t_final on the problem's output grid, the
   integration only) at that tolerance: median over interleaved rounds, all
   methods in the same run. One-off costs (model build, integrator
   construction, code generation, gcc) are measured and reported separately.

Methods: scipy ``solve_ivp`` RK45 and DOP853 on the numpy right-hand side
(what a user would write); CasADi CVODES (BDF/Newton; Adams/Newton;
Adams/functional, the package default with ``simulation.method: adams``)
evaluated by CasADi's virtual machine; the same with the integrator's ``jit``
option (CasADi generates and compiles its ``daeF`` / ``jacF``); and CVODES on
an external library (C of the integrator's DAE ``oracle()`` and its Jacobian,
``gcc -O3 -shared -fPIC``, loaded with ``casadi.external``); and, where the
package has it, ``simulation.compiled: true`` (the package's own generated and
cached right-hand side with all first derivatives), and
``simulation.integrator: dopri5`` (the package's Dormand-Prince 5(4) in
generated C, scipy's RK45 step for step, with its own tolerance scan). Then one ``simulate``
end to end (trajectory and clearance histories on the grid) against the
scipy methods followed by numpy clearances: ``simulate_end_to_end.py``.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import casadi as ca
import numpy as np
from scipy.integrate import solve_ivp

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))

from bench_support import build_external, find_tolerance, machine, time_methods  # noqa: E402,I001
from numpy_model import N_STATE, NumpyModel  # noqa: E402
from simulate_end_to_end import DOPRI5, time_end_to_end  # noqa: E402

from sepcasadi import names  # noqa: E402
from sepcasadi.problem.loader import load_problem  # noqa: E402
from sepcasadi.runtime.simulate import make_integrator, output_grid  # noqa: E402

PROBLEM = ROOT / "problems" / "paper_4deg.yaml"
RESULTS = HERE / "results" / "simulate.json"
BUILD = HERE / "build"
REF_TOL = 1e-13

Runner = Callable[[], np.ndarray]
METRICS = {
    "final": "final CG positions (max over bodies of |r_L - r_L,ref| at t_final)",
    "history": "clearance histories (max over strap-ons and output times)",
    "both": "final CG positions and clearance histories (the larger error)",
}


@dataclass
class Method:
    """One way of computing the trajectory.

    Attributes
    ----------
    name
        Label in the table.
    make
        ``make(tol) -> (runner, stats)``: builds the solver at ``tol``;
        ``runner()`` integrates once and returns the states on the output
        grid, shape (n_output, n_state); ``stats()`` the evaluation counts of
        the last run.
    tol_from
        Name of a method whose results are identical by construction (same
        solver, only the evaluator differs): its tolerance is reused instead
        of scanning (each construction of this method compiles C).
    """

    name: str
    make: Callable[[float], tuple[Runner, Callable[[], dict]]]
    tol_from: str | None = None
    tol: float = math.nan
    errors: dict = field(default_factory=dict)
    build_s: float = math.nan
    times_s: list = field(default_factory=list)
    counts: dict = field(default_factory=dict)
    runner: Runner | None = None


def position_error(X: np.ndarray, X_ref: np.ndarray) -> float:
    """Largest distance [m] between final CG positions of any body."""
    n_body = X.shape[1] // N_STATE
    n = N_STATE
    return max(float(np.linalg.norm(X[-1, n * i:n * i + 3] - X_ref[-1, n * i:n * i + 3]))
               for i in range(n_body))


class Setup:
    """Problem, CasADi model, numpy model, output grid and reference (built once)."""

    def __init__(self, target: float, metric: str) -> None:
        from sepcasadi.model.build import build_model

        self.target = target
        self.metric = metric
        self.one_off: dict[str, float] = {}
        self.problem = load_problem(PROBLEM)
        t0 = time.perf_counter()
        self.model = build_model(self.problem)
        self.one_off["casadi_build_model_s"] = time.perf_counter() - t0
        t0 = time.perf_counter()
        self.numpy_model = NumpyModel.from_model(self.problem, self.model)
        self.one_off["numpy_model_s"] = time.perf_counter() - t0
        self.sim = self.problem.simulation
        self.grid = output_grid(self.sim)
        self.p = self.model.params.nominal()
        self.p_dm = ca.DM(self.p)
        self.x0 = self.numpy_model.x0()
        x0_ca = np.array(self.model.x0(self.p_dm)).ravel()
        if np.abs(x0_ca - self.x0).max() > 1e-12:
            raise RuntimeError("numpy and CasADi initial states differ")
        self.clearance_idx = [self.model.output_table.index(names.clearance(s))
                              for s in self.model.strapon_names]
        self.outputs_map = self.model.outputs.map(len(self.grid))
        self.X_ref = scipy_runner(self, "DOP853", REF_TOL)[0]()
        self.C_ref = self.clearances(self.X_ref)

    def clearances(self, X: np.ndarray) -> np.ndarray:
        """Clearance histories [m], shape (n_output, n_strapon)."""
        Y = np.array(self.outputs_map(self.grid, X.T, self.p_dm)).T
        return Y[:, self.clearance_idx]

    def errors(self, X: np.ndarray) -> dict:
        """Final-position and clearance-history errors [m] against the reference."""
        return {"final_position_m": position_error(X, self.X_ref),
                "clearance_history_m": float(np.abs(self.clearances(X) - self.C_ref).max())}

    def meets_target(self, err: dict) -> bool:
        """Whether the errors meet the target under the chosen metric."""
        keys = {"final": ["final_position_m"], "history": ["clearance_history_m"],
                "both": ["final_position_m", "clearance_history_m"]}[self.metric]
        return max(err[k] for k in keys) <= self.target


def scipy_runner(s: Setup, method: str, tol: float) -> tuple[Runner, Callable[[], dict]]:
    """scipy ``solve_ivp`` on the numpy right-hand side."""
    last = {}
    rhs, t_end = s.numpy_model.rhs, float(s.grid[-1])

    def run() -> np.ndarray:
        sol = solve_ivp(rhs, (0.0, t_end), s.x0, method=method, t_eval=s.grid,
                        rtol=tol, atol=tol)
        if sol.status != 0:
            raise RuntimeError(f"solve_ivp {method} failed: {sol.message}")
        last.update(rhs_evaluations=int(sol.nfev))
        return sol.y.T

    return run, lambda: dict(last)


def casadi_runner(s: Setup, F: ca.Function) -> tuple[Runner, Callable[[], dict]]:
    """A CasADi integrator ``(x0, p) -> xf`` on the output grid."""
    x0_dm = ca.DM(s.x0)

    def run() -> np.ndarray:
        xf = F(x0=x0_dm, p=s.p_dm)["xf"]
        return np.vstack([s.x0, np.array(xf).T])

    def stats() -> dict:
        st = F.stats()
        return {"rhs_evaluations": int(st["nfevals"]), "steps": int(st["nsteps"]),
                "jacobian_evaluations": int(st.get("n_call_jacF", 0))}

    return run, stats


# every option explicit: the problem's own settings (simulation.method) must not leak in
CVODES_VARIANTS = {
    "BDF/Newton": {"linear_multistep_method": "bdf", "nonlinear_solver_iteration": "newton"},
    "Adams/Newton": {"linear_multistep_method": "adams", "nonlinear_solver_iteration": "newton"},
    "Adams/functional": {"linear_multistep_method": "adams",
                         "nonlinear_solver_iteration": "functional"},
}


def cvodes_options(tol: float, variant: str) -> dict:
    """Integrator options for one CVODES variant at ``tol``."""
    return {"abstol": tol, "reltol": tol, "max_num_steps": 200000, **CVODES_VARIANTS[variant]}


def cvodes_vm(s: Setup, variant: str, extra: dict | None = None, compiled: bool = False):
    """Factory: CVODES through ``sepcasadi.runtime.simulate.make_integrator``.

    ``compiled`` sets ``simulation.compiled`` (the package's own compiled
    right-hand side, cached on disk).
    """
    update = {"compiled": bool(compiled)}  # explicit: the problem's default is "auto"

    def make(tol: float):
        sim = s.sim.model_copy(update={"rtol": tol, "atol": tol, **update})
        F = make_integrator(s.model, sim, s.grid, **CVODES_VARIANTS[variant], **(extra or {}))
        return casadi_runner(s, F)
    return make


def dopri5_c(s: Setup):
    """Factory: ``simulation.integrator: dopri5`` (Dormand-Prince 5(4) in compiled C)."""
    def make(tol: float):
        sim = s.sim.model_copy(update={"rtol": tol, "atol": tol, "integrator": "dopri5",
                                       "compiled": True})
        F = make_integrator(s.model, sim, s.grid)
        x0_dm, last = ca.DM(s.x0), {}

        def run() -> np.ndarray:
            out = F(x0=x0_dm, p=s.p_dm)
            last.update(rhs_evaluations=int(out["counts"][0]), steps=int(out["counts"][1]),
                        jacobian_evaluations=0)
            return np.vstack([s.x0, np.array(out["xf"]).T])

        return run, lambda: dict(last)
    return make


def cvodes_external(s: Setup, ext: ca.Function, variant: str):
    """Factory: CVODES on the external (compiled) DAE."""
    def make(tol: float):
        F = ca.integrator("F_ext", "cvodes", ext, float(s.grid[0]), list(s.grid[1:]),
                          cvodes_options(tol, variant))
        return casadi_runner(s, F)
    return make


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark, print the table, write ``benchmarks/results/simulate.json``."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--target", type=float, default=1e-6,
                    help="error [m] every method must reach (default 1e-6)")
    ap.add_argument("--metric", choices=("final", "history", "both"), default="both",
                    help="final CG positions, clearance histories, or both (default)")
    ap.add_argument("--rounds", type=int, default=7, help="interleaved timing rounds")
    ap.add_argument("--quick", action="store_true",
                    help="3 rounds; no jit and no external library (the package's cached "
                         "compiled path stays)")
    ap.add_argument("--no-cache", action="store_true", help="recompile the external library")
    ap.add_argument("--out", type=Path, default=RESULTS, help="JSON output file")
    ap.add_argument("--verbose", action="store_true", help="print every tolerance tried")
    args = ap.parse_args(argv)
    rounds = 3 if args.quick else args.rounds
    machine_info = machine()

    s = Setup(args.target, args.metric)
    t0 = time.perf_counter()
    run_ca, _ = cvodes_vm(s, "BDF/Newton")(REF_TOL)
    cross_check = position_error(run_ca(), s.X_ref)
    s.one_off["reference_s"] = time.perf_counter() - t0

    methods = [
        Method("scipy RK45, numpy rhs", lambda tol: scipy_runner(s, "RK45", tol)),
        Method("scipy DOP853, numpy rhs", lambda tol: scipy_runner(s, "DOP853", tol)),
    ]
    for v in CVODES_VARIANTS:
        methods.append(Method(f"CVODES {v}, CasADi VM", cvodes_vm(s, v)))
    if not args.quick:
        for v in CVODES_VARIANTS:
            methods.append(Method(f"CVODES {v}, jit option", cvodes_vm(s, v, {
                "jit": True, "compiler": "shell",
                "jit_options": {"flags": ["-O3"], "verbose": False}}),
                tol_from=f"CVODES {v}, CasADi VM"))
        ext, ext_times = build_external(s, use_cache=not args.no_cache, build=BUILD)
        s.one_off.update({f"external_{k}": v for k, v in ext_times.items()})
        for v in CVODES_VARIANTS:
            methods.append(Method(f"CVODES {v}, external C", cvodes_external(s, ext, v)))
    # the package's own compiled path (cached on disk; the same states as the VM's, so
    # the VM row's tolerance); in --quick too (no compile once the cache is warm)
    t0 = time.perf_counter()
    try:
        cvodes_vm(s, "BDF/Newton", compiled=True)(1e-8)
        s.one_off["sepcasadi_compiled_make_integrator_s"] = time.perf_counter() - t0
        for v in ("BDF/Newton", "Adams/functional"):
            methods.append(Method(f"CVODES {v}, simulation.compiled",
                                  cvodes_vm(s, v, compiled=True),
                                  tol_from=f"CVODES {v}, CasADi VM"))
        methods.append(Method(DOPRI5, dopri5_c(s)))
    except Exception as exc:  # the package path is optional here
        print(f"  simulation.compiled skipped: {exc}")

    by_name = {m.name: m for m in methods}
    for m in methods:
        t0 = time.perf_counter()
        if m.tol_from is None:
            find_tolerance(s, m, args.verbose)
        else:
            m.tol = by_name[m.tol_from].tol
        scan_s = time.perf_counter() - t0
        t0 = time.perf_counter()
        m.runner, stats = m.make(m.tol)
        m.build_s = time.perf_counter() - t0
        m.errors = s.errors(m.runner())
        m.counts = stats()
        print(f"  {m.name:46s} tol {m.tol:8.2e}  err {m.errors['final_position_m']:8.2e} m"
              f"  (scan {scan_s:5.1f} s, build {m.build_s:6.3f} s)", flush=True)

    time_methods(methods, rounds, min_round_s=0.2)
    end_to_end = time_end_to_end(s, by_name, rounds)

    med = {m.name: statistics.median(m.times_s) for m in methods}
    t_rk45, t_dop = med["scipy RK45, numpy rhs"], med["scipy DOP853, numpy rhs"]
    rows = []
    for m in methods:
        rows.append({
            "method": m.name,
            "tol": float(f"{m.tol:.3e}"),
            "final_position_error_m": float(f"{m.errors['final_position_m']:.3e}"),
            "clearance_history_error_m": float(f"{m.errors['clearance_history_m']:.3e}"),
            **m.counts,
            "time_ms": round(med[m.name] * 1e3, 4),
            "time_iqr_ms": [round(float(q) * 1e3, 4)
                            for q in np.percentile(m.times_s, [25, 75])],
            "samples": len(m.times_s),
            "speedup_vs_rk45": round(t_rk45 / med[m.name], 2),
            "speedup_vs_dop853": round(t_dop / med[m.name], 2),
            "build_s": round(m.build_s, 3),
        })

    print()
    print(f"{s.problem.name}: one trajectory, t = 0..{s.grid[-1]:g} s, {len(s.grid)} output "
          f"times; equal accuracy: {METRICS[args.metric]} within {args.target:g} m of the "
          f"reference (DOP853 at {REF_TOL:g}; CVODES at {REF_TOL:g} differs by "
          f"{cross_check:.1e} m)")
    head = (f"{'method':46s} {'tol':>8s} {'err pos':>8s} {'err clr':>8s} {'n rhs':>6s} "
            f"{'ms':>9s} {'x RK45':>8s} {'x DOP853':>8s} {'build s':>8s}")
    print(head)
    print("-" * len(head))
    for r in rows:
        print(f"{r['method']:46s} {r['tol']:8.1e} {r['final_position_error_m']:8.1e} "
              f"{r['clearance_history_error_m']:8.1e} {r['rhs_evaluations']:6d} "
              f"{r['time_ms']:9.3f} {r['speedup_vs_rk45']:8.1f} {r['speedup_vs_dop853']:8.1f} "
              f"{r['build_s']:8.3f}")
    print("one-off costs [s]: " + ", ".join(
        f"{k} {v:.3g}" if isinstance(v, float) else f"{k} {v}" for k, v in s.one_off.items()))

    result = {
        "benchmark": "simulate",
        "problem": str(PROBLEM.relative_to(ROOT)),
        "what": "one trajectory on the output grid, integration only; median over "
                "interleaved rounds; tolerance per method chosen for equal accuracy",
        "accuracy_target_m": args.target,
        "accuracy_metric": METRICS[args.metric],
        "tolerance_rule": "rtol = atol = tol; loosest of a 5-a-decade grid (1e-3..1e-12) "
                          "from which on every tighter one meets the target",
        "reference": f"scipy DOP853, numpy rhs, rtol=atol={REF_TOL:g}",
        "reference_cross_check_cvodes_m": float(f"{cross_check:.3e}"),
        "speedup": "time of RK45 (or DOP853) / time of the method",
        "machine": {**machine_info, "load_average_at_end": os.getloadavg()[0]},
        "date": time.strftime("%Y-%m-%d"),
        "methods": rows,
        "end_to_end": end_to_end,
        "one_off_s": {k: (round(v, 3) if isinstance(v, float) else v)
                      for k, v in s.one_off.items()},
    }
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=1) + "\n")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
