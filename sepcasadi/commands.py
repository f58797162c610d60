"""The subcommands of ``sepcasadi``: their texts, options and where each study lives.

:data:`COMMANDS` is the table :mod:`sepcasadi.cli` parses and dispatches
from; studies are named as ``"module:function"`` strings and imported only
when their command runs, so ``sepcasadi --help`` loads neither CasADi nor
matplotlib.
"""

from __future__ import annotations

import argparse
import importlib
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from sepcasadi.errors import ProblemError
from sepcasadi.problem.schema import Problem


@dataclass(frozen=True)
class Command:
    """One subcommand: its texts and where its study, report and console live."""

    help: str  # one line in ``sepcasadi --help``
    writes: str  # what it writes, for its own ``--help``
    run: str  # "module:function" of the study, or of a legacy ``run_cli``
    write: str | None = None  # "module:function" of the report's writer
    console: str | None = None  # "module:function" of the console lines
    options: Callable[[Problem, argparse.Namespace], Any] | None = None
    source: bool = False  # the study takes ``source=`` (the problem path, for messages)
    partial: bool = False  # on Ctrl-C the study returns what finished, written as partial
    failed: Callable[[dict[str, Any]], str | None] | None = None  # a written result that
    # is a failure (exit 1, the folder still written): why, from its summary entries


def _design_failed(entries: dict[str, Any]) -> str | None:
    if entries.get("feasible", True):
        return None
    return (f"design infeasible: {entries.get('design_reason', '')}; best achievable margin "
            f"{entries.get('best_margin_m')} m (the best design is written)")


def _worst_case_options(problem: Problem, args: argparse.Namespace) -> Any:
    if args.strapon is not None and args.strapon not in problem.strapons:
        raise ProblemError(f"{args.problem}: --strapon: no strap-on named {args.strapon!r} "
                           f"(have {', '.join(problem.strapons)})")
    options = importlib.import_module("sepcasadi.studies.worst_case").WorstCaseOptions
    return options(strapon=args.strapon, margin=not args.no_margin, objective=args.objective)


def _design_options(problem: Problem, args: argparse.Namespace) -> Any:
    d = problem.design
    if args.trade_curve and d is not None and not d.trade_margins_m:
        raise ProblemError(f"{args.problem}: --trade-curve: design.trade_margins_m is empty "
                           "(no margins to solve)")
    if args.trade_curve and d is not None and d.objective != "energy":
        raise ProblemError(f"{args.problem}: --trade-curve: the trade curve is of least "
                           f"energy; design.objective is {d.objective!r}")
    options = importlib.import_module("sepcasadi.studies.design").DesignOptions
    return options(trade=args.trade_curve)


def _monte_carlo_options(problem: Problem, args: argparse.Namespace) -> Any:
    options = importlib.import_module("sepcasadi.studies.monte_carlo").MonteCarloOptions
    return options(n=args.n, seed=args.seed, workers=args.workers, scheduler=args.scheduler,
                   method=args.method)


COMMANDS: dict[str, Command] = {
    "simulate": Command(
        help="one nominal separation run",
        writes="Integrates the problem at its nominal values. Writes summary.json, "
               "trajectory.csv (one row per output time, columns 'name [unit]'), params.json "
               "(every model parameter with its unit) and the figures lateral_gap.png, "
               "attitude.png, sideslip.png (when forces.aero is on) and trace.png.",
        run="sepcasadi.studies.nominal:run_nominal",
        write="sepcasadi.report.nominal:write_nominal",
        console="sepcasadi.report.nominal:console_nominal"),
    "heuristic": Command(
        help="the paper's studies: nominal and adverse aerodynamics (Figs. 6-11)",
        writes="Runs the nominal separation and the paper's 'worse combination': every "
               "aerodynamic multiplier moved by uncertainty.aero_fraction (25 % in the paper) "
               "towards its adverse side, chosen by the sign of its AD derivative on the "
               "clearance metric. Needs forces.aero: true. Writes summary.json (the adverse "
               "case at top level, the nominal under 'nominal', the multipliers and the "
               "paper's findings, the aero reading used and the assumption ledger), "
               "assumptions.json (the hazard metric, nominal and adverse, under each "
               "assumption the paper leaves open and its alternative), "
               "trajectory_nominal.csv, trajectory_adverse.csv, fig03-fig05 (free body and "
               "the Table 1 check) and fig06-fig11 (the paper's Figs. 6-11) plus "
               "attitude_adverse.png.",
        run="sepcasadi.studies.paper:run_paper_study",
        write="sepcasadi.report.paper:write_paper",
        console="sepcasadi.report.paper:console_paper"),
    "worst-case": Command(
        help="worst case of the uncertainty box by NLP (IPOPT), verified, and its margin",
        writes="Minimises the clearance metric over the uncertainty box (IPOPT from several "
               "starts, checked against the heuristic, the corners and a sample, re-simulated "
               "at tight tolerance) and finds the robustness margin. Writes summary.json (the "
               "worst case against nominal and heuristic, the margin, the solver record and "
               "sensitivities), trajectory.csv of the worst case, lateral_gap.png, trace.png "
               "and tornado.png.",
        run="sepcasadi.studies.worst_case:run_worst_case",
        write="sepcasadi.report.worst_case:write_worst_case",
        console="sepcasadi.report.worst_case:console_worst_case",
        options=_worst_case_options),
    "monte-carlo": Command(
        help="dispersions: probability of re-contact with its confidence bound",
        writes="Draws the problem's dispersions (masses, inertias, springs, aero, initial "
               "rates: the 'dispersions' section), runs every sample on this machine or a Dask "
               "cluster and estimates the probability of failure (any contact, a hazard-metric "
               "clearance below dispersions.requirement_m, or a failed integration), with a "
               "95 % interval (importance sampling when no sample fails). Writes summary.json (the "
               "probability, its interval, clearance quantiles, the most influential "
               "parameters), samples.csv and the figures clearance_histogram.png and "
               "clearance_vs_parameters.png. On Ctrl-C the samples finished so far are "
               "written, marked partial (exit 130).",
        run="sepcasadi.studies.monte_carlo:run_monte_carlo",
        write="sepcasadi.report.monte_carlo:write_monte_carlo",
        console="sepcasadi.report.monte_carlo:console_monte_carlo",
        options=_monte_carlo_options, source=True, partial=True),
    "critical-slope": Command(
        help="the free-body slopes at which separation turns into a collision",
        writes="Sweeps and bisects the free-body yawing-moment and side-force slopes (both "
               "strap-ons together), nominal and adverse aerodynamics, for the slope at "
               "which the hazard metric's minimum clearance crosses zero; the default "
               "data's own slopes and verdict beside. Needs forces.aero: true. Writes "
               "summary.json (critical_yawing_moment_slope_per_rad, "
               "critical_side_force_slope_per_rad, the sweeps) and critical_slope.png.",
        run="sepcasadi.studies.critical_slope:run_critical_slope",
        write="sepcasadi.report.critical_slope:write_critical_slope",
        console="sepcasadi.report.critical_slope:console_critical_slope"),
    "design": Command(
        help="spring design by NLP (IPOPT), robust to the uncertainty box, verified",
        writes="Designs the springs of the problem's 'design' section (stiffness and "
               "compression groups within bounds): least stored energy or peak force with "
               "the hazard metric's min_clearance_m at least the required margin, or the "
               "largest margin within a budget; robust by scenario iteration with a "
               "worst-case search at each design; re-simulated at tight tolerance, nominal "
               "and worst case, against the problem file's own springs; with --trade-curve also "
               "the trade curve of design.trade_margins_m (the slow part, off by default). "
               "Writes summary.json (design: problem-file path -> value for --set, objective, "
               "required_margin_m, nominal_min_clearance_m, worst_min_clearance_m, scenarios, "
               "paper_design, solver, trade_curve_computed, trade_curve) and "
               "design_clearance.png; with --trade-curve also trade_curve.png and "
               "trade_curve.csv. A requirement the "
               "bounds cannot meet is written as infeasible with the best achievable design, "
               "and the command exits 1.",
        run="sepcasadi.studies.design:run_design",
        write="sepcasadi.report.design:write_design",
        console="sepcasadi.report.design:console_design",
        options=_design_options, failed=_design_failed),
    "codegen": Command(
        help="C code of the dynamics, compiled and checked",
        writes="Writes C99 sources of the right-hand side, outputs, Jacobians, one RK4 step "
               "and a whole trajectory, a header documenting every input and output, a "
               "Makefile, params.txt and an example program; compiles and checks them "
               "against the symbolic model where a C compiler is found. Writes summary.json "
               "with the errors measured.",
        run="sepcasadi.export_c.command:run_cli"),
}
