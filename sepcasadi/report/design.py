"""Report of the design study: summary entries, the trade curve and clearance figures.

Reads a :class:`~sepcasadi.studies.design_result.DesignResult`; never
simulates. Figures use matplotlib's object-oriented API
(:class:`matplotlib.figure.Figure`, no pyplot, no backend switch).
"""

from __future__ import annotations

import csv
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from sepcasadi import names
from sepcasadi.report.console import verdict
from sepcasadi.studies.design_result import Assessment, DesignResult

FILES = ("design_clearance.png", "trade_curve.png", "trade_curve.csv")


def _assessment(a: Assessment, box_names: tuple[str, ...]) -> dict[str, Any]:
    return {"energy_J": a.energy, "peak_spring_force_N": a.peak_force,
            "nominal_min_clearance_m": a.nominal_hazard.min_clearance_m,
            "worst_min_clearance_m": a.worst_hazard.min_clearance_m,
            "worst_search_min_clearance_m": a.worst_search_value,
            "worst_case": dict(zip(box_names, a.worst_theta.tolist(), strict=True)),
            "max_tipoff_rate_deg_s": float(np.degrees(a.max_tipoff_rate)),
            "tipoff": {"nominal": [b.as_summary() for b in a.nominal_tipoff],
                       "worst": [b.as_summary() for b in a.worst_tipoff]},
            "nominal": a.nominal_hazard.as_summary(), "worst": a.worst_hazard.as_summary()}


def summary_entries(r: DesignResult) -> dict[str, Any]:
    """The summary.json entries of the study (head keys aside).

    Top-level ``collision``, ``verdict``, ``reason``, ``min_clearance_m``,
    ``bodies`` and ``definitions`` are the hazard metric of the design at its
    verified worst case (the nominal is under ``nominal``); why the design is
    what it is (feasible or not) is ``design_reason``.
    """
    d = r.design
    paper = None
    if r.paper is not None:
        paper = {"design": dict(r.paper_assignment or {}),
                 "variables": dict(zip(r.variables, r.paper.x.tolist(), strict=True)),
                 **_assessment(r.paper, r.box_names)}
    return {
        **d.worst_hazard.as_summary(),
        "feasible": r.feasible,
        "design_reason": r.reason,
        "design": dict(r.assignment),
        "variables": {v: {"value": float(x), "low": float(lo), "high": float(hi)}
                      for v, x, lo, hi in zip(r.variables, r.x, r.lower, r.upper, strict=True)},
        "objective": r.objective,
        "required_margin_m": r.required_margin_m,
        "best_margin_m": r.best_margin_m,
        "nominal_min_clearance_m": d.nominal_hazard.min_clearance_m,
        "worst_min_clearance_m": d.worst_hazard.min_clearance_m,
        "energy_J": d.energy,
        "peak_spring_force_N": d.peak_force,
        "max_tipoff_rate_deg_s": float(np.degrees(d.max_tipoff_rate)),
        "requirements": dict(r.requirements),
        "robust": r.robust,
        "scenarios": [dict(zip(r.box_names, np.asarray(w).tolist(), strict=True))
                      for w in r.scenarios],
        "rounds": [{"scenarios": s.n_scenarios,
                    "variables": dict(zip(r.variables, s.x.tolist(), strict=True)),
                    "objective": s.objective_value, "nlp_status": s.nlp_status,
                    "nlp_iterations": s.nlp_iterations, "nlp_s": s.nlp_seconds,
                    "nlp_attempts": list(s.nlp_attempts),
                    "worst_search_value_m": s.worst_value, "worst_s": s.worst_seconds}
                   for s in r.steps],
        "final_worst_case": _assessment(d, r.box_names),
        "paper_design": paper,
        "trade_curve_computed": r.trade_computed,
        "trade_curve": [{"required_margin_m": p.required_margin_m, "feasible": p.feasible,
                         "energy_J": p.energy,
                         "nominal_min_clearance_m": p.nominal_min_clearance_m,
                         "worst_min_clearance_m": p.worst_min_clearance_m,
                         "max_tipoff_rate_deg_s": p.max_tipoff_rate_deg_s,
                         "scenarios": p.n_scenarios, "optimal": p.optimal,
                         "nlp_converged": p.optimal, "note": p.note}
                        for p in r.trade],
        "solver": dict(r.solver),
        "integrator": {"search": r.search_settings.as_dict(),
                       "verification": r.verify_settings.as_dict()},
        "timings_s": dict(r.timings_s),
        "warnings": list(r.warnings),
    }


def clearance_figure(r: DesignResult) -> Figure:
    """Each strap-on's clearance to the core: the design and the paper's springs,
    nominal and at each one's worst case (tight-tolerance re-simulations)."""
    fig = Figure(figsize=(11, 4.5))
    strapons = r.design.nominal.model.strapon_names
    axes = fig.subplots(1, len(strapons), sharey=True, squeeze=False)[0]
    cases = [("design, nominal", r.design.nominal, "C0", "-"),
             ("design, worst case", r.design.worst, "C0", "--")]
    if r.paper is not None:
        cases += [("paper springs, nominal", r.paper.nominal, "C3", "-"),
                  ("paper springs, worst case", r.paper.worst, "C3", "--")]
    for ax, s in zip(axes, strapons, strict=True):
        for label, traj, color, ls in cases:
            ax.plot(traj.t, traj[names.clearance(s)], color=color, ls=ls, label=label)
        ax.axhline(r.required_margin_m, color="k", ls=":", lw=1, label="required margin")
        ax.axhline(0.0, color="k", lw=0.8)
        # the clearance grows to tens of metres once clear: show the passage past the core
        low = min(float(traj[names.clearance(s)].min()) for _, traj, _, _ in cases)
        ax.set_ylim(min(-0.05, low - 0.05), 1.0)
        ax.set_title(s)
        ax.set_xlabel("time [s]")
        ax.grid(True, alpha=0.3)
    axes[0].set_ylabel("clearance to core [m]")
    axes[0].legend(fontsize=8)
    fig.suptitle(f"{r.problem_name}: designed springs against the paper's")
    fig.tight_layout()
    return fig


def trade_figure(r: DesignResult) -> Figure:
    """Least stored energy against required margin, each design's worst case beside it."""
    fig = Figure(figsize=(10, 4.2))
    ax, ax2 = fig.subplots(1, 2)
    ok = [p for p in r.trade if p.feasible and p.optimal]
    if ok:
        ax.plot([p.required_margin_m for p in ok], [p.energy / 1e3 for p in ok], "o-",
                label="least-energy design (NLP converged)")
        ax2.plot([p.required_margin_m for p in ok], [p.worst_min_clearance_m for p in ok],
                 "o-", label="worst case (verified)")
        ax2.plot([p.required_margin_m for p in ok], [p.nominal_min_clearance_m for p in ok],
                 "s--", label="nominal (verified)")
    loose = [p for p in r.trade if p.feasible and not p.optimal]
    if loose:
        ax.plot([p.required_margin_m for p in loose], [p.energy / 1e3 for p in loose], "v",
                mfc="w", color="C1", ls="none",
                label="NLP not converged: a feasible upper bound, not a design")
    for p in r.trade:
        if not p.feasible:
            ax.axvline(p.required_margin_m, color="C3", ls=":", label="infeasible")
    if r.paper is not None:
        ax.axhline(r.paper.energy / 1e3, color="C3", ls="--", label="paper springs")
    lim = [min([p.required_margin_m for p in r.trade], default=0.0),
           max([p.required_margin_m for p in r.trade], default=0.1)]
    ax2.plot(lim, lim, "k:", lw=1, label="= required")
    ax.set_xlabel("required margin [m]")
    ax.set_ylabel("stored spring energy [kJ]")
    ax2.set_xlabel("required margin [m]")
    ax2.set_ylabel("min clearance [m]")
    for a in (ax, ax2):
        a.grid(True, alpha=0.3)
        a.legend(fontsize=8)
    fig.suptitle(f"{r.problem_name}: trade curve (robust designs)")
    fig.tight_layout()
    return fig


def _trade_csv(r: DesignResult, path: Path) -> None:
    with path.open("w", newline="") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(["required_margin [m]", "feasible", "energy [J]",
                    "nominal_min_clearance [m]", "worst_min_clearance [m]", "scenarios",
                    "nlp_converged", *[f"{v}" for v in r.variables]])
        for p in r.trade:
            xs = [] if p.x is None else [f"{v:.10g}" for v in p.x]
            w.writerow([f"{p.required_margin_m:.10g}", p.feasible,
                        "" if p.energy is None else f"{p.energy:.10g}",
                        p.nominal_min_clearance_m, p.worst_min_clearance_m, p.n_scenarios,
                        p.optimal, *xs])


def write_design(result: DesignResult, folder: Path) -> dict[str, Any]:
    """The figures and the trade-curve table; returns the summary entries."""
    folder = Path(folder)
    files = ["design_clearance.png"]
    clearance_figure(result).savefig(folder / "design_clearance.png", dpi=120)
    if result.trade:
        trade_figure(result).savefig(folder / "trade_curve.png", dpi=120)
        _trade_csv(result, folder / "trade_curve.csv")
        files += ["trade_curve.png", "trade_curve.csv"]
    return {**summary_entries(result), "files": files}


def console_design(result: DesignResult) -> list[str]:
    """The answer in a few lines: the design, its margins and energy, against the paper's."""
    d = result.design
    head = "design" if result.feasible else "INFEASIBLE: best achievable design"
    values = ", ".join(f"{v} = {x:.6g}" for v, x in zip(result.variables, result.x, strict=True))
    lines = [f"{head} ({result.objective}): {values}",
             f"  {result.reason}",
             f"  worst case of the design: {verdict(d.worst_hazard.as_summary())}; "
             f"{d.worst_hazard.reason}",
             f"  nominal of the design: {verdict(d.nominal_hazard.as_summary())}",
             f"  required margin {result.required_margin_m:.4f} m; nominal "
             f"{d.nominal_hazard.min_clearance_m:.4f} m, worst case "
             f"{d.worst_hazard.min_clearance_m:.4f} m (verified at tight tolerance); "
             f"energy {d.energy:.1f} J, peak spring force {d.peak_force / 1e3:.1f} kN; "
             f"largest tip-off rate {np.degrees(d.max_tipoff_rate):.3f} deg/s; "
             f"{len(result.scenarios)} scenario(s)"]
    if result.best_margin_m is not None:
        lines.append(f"  margin reached: {result.best_margin_m:.4f} m")
    if result.paper is not None:
        p = result.paper
        lines.append(f"  paper springs: nominal {p.nominal_hazard.min_clearance_m:.4f} m, "
                     f"worst case {p.worst_hazard.min_clearance_m:.4f} m, energy "
                     f"{p.energy:.1f} J")
    for pt in result.trade:
        lines.append(f"  trade: margin {pt.required_margin_m:.3f} m -> "
                     + (f"{pt.energy:.1f} J (worst {pt.worst_min_clearance_m:.4f} m)"
                        + ("" if pt.optimal else ", NLP not converged: an upper bound, "
                           "not a design")
                        if pt.feasible else "infeasible"))
    return lines
