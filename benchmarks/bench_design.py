"""Benchmark: the whole robust spring design of the paper problem, each phase timed.

How to run (from the repository root; 1-4 min on this shared 2-core machine,
plus a one-off 30 s the first time the compiled C libraries are built, then
cached)::

    python benchmarks/bench_design.py                # writes benchmarks/results/design.json
    python benchmarks/bench_design.py --vm           # CasADi's VM instead of compiled C
    python benchmarks/bench_design.py --trade-curve  # also the trade curve (as
                                                     # ``design --trade-curve``), written to
                                                     # results/design_trade_curve.json

What is timed: ``run_design`` on ``problems/paper_4deg.yaml`` (energy
objective, 5 cm required margin, the 25 % aero box), from the validated
problem to the verified design: build (model, evaluator, design Functions),
the design (scenario iteration: each round's design NLP and worst-case
search, listed; the tight-tolerance verification and any polish), the
assessment of the paper's springs (worst-case search and re-simulations)
and, with ``--trade-curve``, the trade curve (off by default, as in the
command). Targets: 60 s without the trade curve, 120 s with it. The load average is recorded at
start and end (other work shares the machine).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # this checkout's package, not an installed one

from sepcasadi.problem.loader import load_problem  # noqa: E402
from sepcasadi.studies.design import DesignOptions, run_design  # noqa: E402


def main() -> None:
    """Run the benchmark and write benchmarks/results/design.json."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--vm", action="store_true", help="CasADi's VM (default compiled C)")
    ap.add_argument("--trade-curve", action="store_true", help="also the trade curve")
    args = ap.parse_args()
    problem = load_problem(ROOT / "problems" / "paper_4deg.yaml")
    load0 = os.getloadavg()
    tic = time.perf_counter()
    r = run_design(problem, DesignOptions(compiled=not args.vm, trade=args.trade_curve))
    total = time.perf_counter() - tic
    out = {
        "backend": "vm" if args.vm else "compiled",
        "total_s": total,
        "phases_s": dict(r.timings_s),
        "rounds": [{"scenarios": s.n_scenarios, "nlp_s": s.nlp_seconds,
                    "nlp_iterations": s.nlp_iterations, "nlp_status": s.nlp_status,
                    "nlp_attempts": list(s.nlp_attempts),
                    "worst_s": s.worst_seconds, "worst_value_m": s.worst_value,
                    "objective": s.objective_value} for s in r.steps],
        "trade": [{"required_margin_m": t.required_margin_m, "feasible": t.feasible,
                   "nlp_converged": t.optimal, "energy_J": t.energy,
                   "worst_min_clearance_m": t.worst_min_clearance_m, "note": t.note}
                  for t in r.trade],
        "feasible": r.feasible,
        "design": dict(zip(r.variables, r.x.tolist(), strict=True)),
        "energy_J": r.design.energy,
        "nominal_min_clearance_m": r.design.nominal_hazard.min_clearance_m,
        "worst_min_clearance_m": r.design.worst_hazard.min_clearance_m,
        "trade_curve": args.trade_curve,
        "target_s": 120.0 if args.trade_curve else 60.0,
        "loadavg_start": load0,
        "loadavg_end": os.getloadavg(),
    }
    print(json.dumps(out, indent=2))
    path = ROOT / "benchmarks" / "results" / ("design_trade_curve.json" if args.trade_curve
                                              else "design.json")
    path.write_text(json.dumps(out, indent=2) + "\n")


if __name__ == "__main__":
    main()
