"""Benchmark: the worst-case search of the paper problem, its parts, and one simulation.

How to run (from the repository root; about 1.5 min for the default two
variants, plus a one-off 30-60 s the first time the compiled variant builds
its C libraries, which are then cached by ``sepcasadi.export_c``)::

    python benchmarks/bench_worst_case.py             # writes benchmarks/results/worst_case.json
    python benchmarks/bench_worst_case.py --vm-only   # CasADi's VM only (no gcc)
    python benchmarks/bench_worst_case.py --study     # also the whole command (corners, margin)
    python benchmarks/bench_worst_case.py --margin    # the whole command on paper_1p2deg.yaml,
                                                      # its margin against the old probes;
                                                      # writes results/worst_case_margin.json

What is timed, all in the same run, for CasADi's virtual machine and for
``simulation.compiled: true`` (the evaluator on compiled C,
:mod:`sepcasadi.runtime.compiled`):

- one simulation: ``sepcasadi.runtime.simulate.simulate`` of the nominal case at the
  problem's tolerances (CVODES BDF, 1e-10; 301 output times, all outputs),
  the integrator built once and reused, as a study would; the cold call
  (integrator built inside) for information;
- one gradient of the clearance metric (its active entry: the windward
  clearance at t = 0.5 s) with respect to the 10 aero multipliers, through
  the Function built once: CVODES adjoint ("adj", what IPOPT uses) and
  forward ("fwd", 10 directions) sensitivities, at the search settings
  (Adams, functional iteration, 1e-8) and at the simulation's (BDF, 1e-10);
- exhaustive corner enumeration: the window metric at all 1024 corners
  (``EntryFamily.evaluate_many``, 2 threads, at the search settings);
- the whole worst-case search: from the validated problem to the verified
  worst case (build the model and the NLP, nominal run and gradient, the
  paper's heuristic, IPOPT from 6 starts, accurate re-simulation of the
  optimum), i.e. ``run_worst_case`` without corner enumeration, dense
  sample and margin;
- with ``--study``: the whole ``sepcasadi worst-case`` study once, with its
  own breakdown (``timings_s``).

``--margin``: ``run_worst_case`` on ``problems/paper_1p2deg.yaml`` (margin
included, compiled), the current search against the previous one (every
margin probe a full multistart, each IPOPT run to its optimum even once it
collides, IPOPT's default ``acceptable_iter`` everywhere),
alternated ``--repeats`` times: wall times per phase, their ratios, the
margin brackets, and the IPOPT evaluations (objective and gradient calls:
the load-independent cost) of each.

Medians over ``--repeats`` (the machine is shared with other work: the load
average is recorded at start and end).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import casadi as ca
import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
PROBLEM = ROOT / "problems" / "paper_4deg.yaml"
RESULTS = HERE / "results" / "worst_case.json"

sys.path.insert(0, str(ROOT))

from sepcasadi.problem.loader import load_problem  # noqa: E402
from sepcasadi.runtime.settings import IntegratorSettings  # noqa: E402
from sepcasadi.runtime.simulate import make_integrator, simulate  # noqa: E402
from sepcasadi.solvers import formulation  # noqa: E402
from sepcasadi.studies import worst_case, worst_case_margin  # noqa: E402
from sepcasadi.studies.worst_case import (  # noqa: E402
    WorstCaseOptions,
    build_search,
    run_worst_case,
)


def median_time(fn: Callable[[], object], repeats: int, warm: int = 1) -> float:
    """Median wall time [s] of ``fn()`` over ``repeats`` calls after ``warm`` calls."""
    for _ in range(warm):
        fn()
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def gradient_functions(point: ca.Function) -> tuple[ca.Function, ca.Function]:
    """(adjoint, forward) gradient Functions ``(theta, q) -> (value, gradient)``.

    Built explicitly from the point Function's ``reverse(1)`` (one adjoint
    sweep: CVODES backward) and ``forward(n)`` (n forward sensitivities):
    ``ca.jtimes`` of a scalar falls back to the reverse mode.
    """
    n, nq = point.size1_in(0), point.size1_in(1)
    th, q = ca.MX.sym("theta", n), ca.MX.sym("q", nq)
    v = point(th, q)
    adj = ca.Function("grad_adj", [th, q], [v, point.reverse(1)(th, q, v, 1.0)[0]])
    fwd = ca.Function("grad_fwd", [th, q],
                      [v, point.forward(n)(th, q, v, ca.DM.eye(n), ca.DM.zeros(nq, n)).T])
    return adj, fwd


def bench_gradients(setup: Any, sim: Any, repeats: int) -> dict[str, Any]:
    """Gradient of the metric's active entry: adjoint and forward, search and tight settings."""
    from sepcasadi.solvers.hazard_entries import hazard_family

    box, family = setup.box, setup.family
    out: dict[str, Any] = {}
    entry = int(np.argmin(family.evaluate(box.nominal)))
    q = family.q_table[entry]
    out["active_entry"] = family.labels[entry]
    grads: dict[str, Any] = {}
    accurate = setup.evaluator.with_settings(IntegratorSettings.accurate(sim))
    for label, fam in (("search", family),
                       ("simulation_tolerance", hazard_family(accurate, setup.strapons))):
        point = fam.objective
        adj, fwd = gradient_functions(point)
        g_a = np.array(adj(box.nominal, q)[1]).ravel()
        g_f = np.array(fwd(box.nominal, q)[1]).ravel()
        grads[label] = {
            "adj_s": median_time(lambda a=adj: a(box.nominal, q), repeats),
            "fwd_s": median_time(lambda f=fwd: f(box.nominal, q), repeats),
            "value_s": median_time(lambda f=point: f(box.nominal, q), repeats),
            "adj_vs_fwd_max_rel_diff": float(np.abs(g_a - g_f).max() / np.abs(g_a).max()),
        }
    out["gradient"] = grads
    return out


def print_phases(label: str, breakdown: dict[str, float], total: float, sim_s: float) -> None:
    """Each phase's time and its ratio to one simulation."""
    print(f"{label}: {total:.2f} s in all, one simulation {1e3 * sim_s:.2f} ms")
    for phase, t in breakdown.items():
        print(f"  {phase:24s} {t:8.3f} s  = {t / sim_s:9.0f} simulations")


def bench_variant(compiled: bool, repeats: int, study: bool) -> dict[str, Any]:
    """All timings of one variant (VM or compiled)."""
    overrides = [f"simulation.compiled={'true' if compiled else 'false'}"]
    problem = load_problem(PROBLEM, overrides)
    out: dict[str, Any] = {"compiled": compiled}

    t0 = time.perf_counter()
    setup = build_search(problem, options=WorstCaseOptions(compiled=compiled))
    out["build_search_s"] = time.perf_counter() - t0
    model, box, family = setup.model, setup.box, setup.family
    p = model.params.nominal()
    sim = problem.simulation
    integ = make_integrator(model, sim)
    out["simulation_s"] = median_time(lambda: simulate(model, p, sim, integ), repeats)
    out["simulation_cold_s"] = median_time(lambda: simulate(model, p, sim), max(3, repeats // 3))

    out.update(bench_gradients(setup, sim, repeats))

    corners = box.corners()
    t0 = time.perf_counter()
    values = family.evaluate_many(corners, threads=2).min(axis=1)
    out["corners_s"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    family.evaluate_many(corners[:128], threads=1)
    out["corners_serial_per_point_s"] = (time.perf_counter() - t0) / 128
    out["corners_n"] = len(corners)
    out["corners_min_clearance_m"] = float(values.min())

    search_opts = WorstCaseOptions(compiled=compiled, corners=False, n_samples=0, margin=False)
    times, result = [], None
    for _ in range(max(1, repeats // 3)):
        t0 = time.perf_counter()
        result = run_worst_case(problem, search_opts)
        times.append(time.perf_counter() - t0)
    assert result is not None
    out["search_s"] = statistics.median(times)
    out["search_breakdown_s"] = dict(result.timings_s)
    out["search_starts"] = len(result.search.starts)
    out["search_starts_at_best"] = result.search.n_at_best
    out["search_iterations"] = [r.iterations for r in result.search.starts]
    out["worst_min_clearance_m"] = result.worst_value
    out["verified_min_clearance_m"] = result.verified.value

    sim_s, grads = out["simulation_s"], out["gradient"]
    out["ratios"] = {
        "gradient_adj_search_over_simulation": grads["search"]["adj_s"] / sim_s,
        "gradient_adj_simtol_over_simulation": grads["simulation_tolerance"]["adj_s"] / sim_s,
        "gradient_fwd_search_over_simulation": grads["search"]["fwd_s"] / sim_s,
        "search_over_simulation": out["search_s"] / sim_s,
        "corners_over_simulation": out["corners_s"] / sim_s,
    }
    out["targets"] = {"search_within_5_s": out["search_s"] <= 5.0,
                      "gradient_within_5x_simulation":
                          grads["search"]["adj_s"] <= 5.0 * sim_s}
    if study:
        t0 = time.perf_counter()
        full = run_worst_case(problem, WorstCaseOptions(compiled=compiled))
        out["study_s"] = time.perf_counter() - t0
        out["study_breakdown_s"] = dict(full.timings_s)
        out["study_margin"] = full.margin.margin if full.margin else None
        print_phases(f"whole study ({'compiled' if compiled else 'VM'})", full.timings_s,
                     out["study_s"], out["simulation_s"])
    return out


class _Tally:
    """Counts IPOPT's objective and gradient evaluations of every WorstCaseNLP.solve."""

    def __init__(self) -> None:
        self.f = self.grad = self.solves = 0

    def __enter__(self) -> _Tally:
        self._orig = formulation.WorstCaseNLP.solve
        tally = self

        def solve(nlp: Any, *args: Any, **kw: Any) -> Any:
            sol = tally._orig(nlp, *args, **kw)
            tally.solves += 1
            tally.f += sol.evaluations.get("n_call_nlp_f", 0)
            tally.grad += sol.evaluations.get("n_call_nlp_grad_f", 0)
            return sol

        formulation.WorstCaseNLP.solve = solve  # type: ignore[method-assign]
        return self

    def __exit__(self, *exc: object) -> None:
        formulation.WorstCaseNLP.solve = self._orig  # type: ignore[method-assign]


def _previous_margin_probes() -> Callable[[], None]:
    """Make the study search as before: the margin probes without the colliding-start
    shortcut and the stop at the first colliding iterate, and IPOPT's default
    acceptable_iter in every search; returns the undo."""
    prober, wcm = worst_case_margin.MarginProber, worst_case_margin
    saved = (prober._colliding_start, dict(wcm.MARGIN_IPOPT), wcm.MARGIN_STOP_BELOW,
             dict(worst_case.SEARCH_IPOPT))
    prober._colliding_start = lambda self, s, starts: None  # type: ignore[method-assign]
    wcm.MARGIN_IPOPT.clear()
    wcm.MARGIN_STOP_BELOW = None
    worst_case.SEARCH_IPOPT.clear()

    def undo() -> None:
        prober._colliding_start = saved[0]  # type: ignore[method-assign]
        wcm.MARGIN_IPOPT.update(saved[1])
        wcm.MARGIN_STOP_BELOW = saved[2]
        worst_case.SEARCH_IPOPT.update(saved[3])

    return undo


def bench_margin(repeats: int) -> dict[str, Any]:
    """The whole study on paper_1p2deg.yaml, current margin against the previous probes."""
    problem = load_problem(ROOT / "problems" / "paper_1p2deg.yaml")
    opts = WorstCaseOptions(compiled=True)
    run_worst_case(problem, WorstCaseOptions(compiled=True, margin=False))  # warm the cache
    runs: dict[str, list[dict[str, Any]]] = {"previous": [], "current": []}
    for k in range(max(1, repeats)):
        for key in (("previous", "current") if k % 2 == 0 else ("current", "previous")):
            undo = _previous_margin_probes() if key == "previous" else (lambda: None)
            try:
                with _Tally() as tally:
                    t0 = time.perf_counter()
                    r = run_worst_case(problem, opts)
                    wall = time.perf_counter() - t0
            finally:
                undo()
            m = r.margin
            runs[key].append({"wall_s": wall, "phases_s": dict(r.timings_s),
                              "margin": m.margin if m else None,
                              "s_collision": m.s_collision if m else None,
                              "probes": len(m.steps) if m else 0,
                              "worst_min_clearance_m": r.worst_value,
                              "ipopt_solves": tally.solves, "ipopt_f_calls": tally.f,
                              "ipopt_grad_calls": tally.grad})
    med = {k: {"wall_s": statistics.median(x["wall_s"] for x in v),
               "margin_s": statistics.median(x["phases_s"]["margin_s"] for x in v)}
           for k, v in runs.items()}
    return {"problem": "problems/paper_1p2deg.yaml", "runs": runs, "median": med,
            "ratio_current_over_previous": {
                k: med["current"][k] / med["previous"][k] for k in ("wall_s", "margin_s")},
            "target_s": 10.0}


def machine() -> dict[str, Any]:
    """Where it ran."""
    return {"platform": platform.platform(), "python": platform.python_version(),
            "casadi": ca.__version__, "numpy": np.__version__, "cpus": os.cpu_count(),
            "processor": platform.processor() or platform.machine()}


def main(argv: list[str] | None = None) -> int:
    """Run, print a table, write ``benchmarks/results/worst_case.json``."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=9, help="timing repeats (median)")
    ap.add_argument("--vm-only", action="store_true", help="skip the compiled variant")
    ap.add_argument("--study", action="store_true", help="also time the whole study once")
    ap.add_argument("--margin", action="store_true",
                    help="only the whole study on paper_1p2deg.yaml, margin old against new")
    ap.add_argument("--out", type=Path, default=RESULTS, help="JSON output file")
    args = ap.parse_args(argv)
    load_start = os.getloadavg()
    if args.margin:
        res = {"date": time.strftime("%Y-%m-%d %H:%M"), "machine": machine(),
               "load_average_start": load_start, **bench_margin(args.repeats),
               "load_average_end": os.getloadavg()}
        out = args.out if args.out != RESULTS else RESULTS.with_name("worst_case_margin.json")
        out.write_text(json.dumps(res, indent=2) + "\n")
        print(json.dumps({k: res[k] for k in ("median", "ratio_current_over_previous",
                                              "load_average_start", "load_average_end")},
                         indent=2))
        return 0
    variants = [False] if args.vm_only else [False, True]
    results = {("compiled" if c else "vm"): bench_variant(c, args.repeats, args.study)
               for c in variants}
    report = {
        "benchmark": "worst-case search, paper problem (problems/paper_4deg.yaml)",
        "date": time.strftime("%Y-%m-%d %H:%M"),
        "machine": machine(),
        "load_average_start": load_start,
        "load_average_end": os.getloadavg(),
        "repeats": args.repeats,
        "variants": results,
    }
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(report, indent=2) + "\n")
    print(f"{'':34s}" + "".join(f"{k:>14s}" for k in results))
    rows = [("one simulation [ms]", lambda r: 1e3 * r["simulation_s"]),
            ("gradient adj, search [ms]", lambda r: 1e3 * r["gradient"]["search"]["adj_s"]),
            ("gradient fwd, search [ms]", lambda r: 1e3 * r["gradient"]["search"]["fwd_s"]),
            ("gradient adj, 1e-10 BDF [ms]",
             lambda r: 1e3 * r["gradient"]["simulation_tolerance"]["adj_s"]),
            ("gradient / simulation", lambda r: r["ratios"]["gradient_adj_search_over_simulation"]),
            ("1024 corners [s]", lambda r: r["corners_s"]),
            ("whole search [s]", lambda r: r["search_s"]),
            ("search / simulation", lambda r: r["ratios"]["search_over_simulation"])]
    if args.study:
        rows.append(("whole study [s]", lambda r: r["study_s"]))
    for label, fn in rows:
        print(f"{label:34s}" + "".join(f"{fn(r):14.3f}" for r in results.values()))
    print(f"load average {load_start} -> {report['load_average_end']}; wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
