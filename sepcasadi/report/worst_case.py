"""Report of the worst-case study: summary entries, figures, tables and the console lines.

Reads a :class:`~sepcasadi.studies.worst_case_result.WorstCaseResult`; never
simulates (the result carries every trajectory drawn or summarised here).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from sepcasadi import names
from sepcasadi.report import figures
from sepcasadi.report.console import clearance_lines, verdict
from sepcasadi.report.tornado import panel_from_gradient, tornado
from sepcasadi.report.writer import write_trajectory_csv
from sepcasadi.solvers.box import UncertainBox
from sepcasadi.solvers.continuation import ContinuationMargin
from sepcasadi.solvers.multistart import SearchResult, StartResult
from sepcasadi.studies.worst_case_contact import EarliestContact
from sepcasadi.studies.worst_case_result import MarginEnd, Sensitivity, WorstCaseResult

FILES = ("lateral_gap.png", "trace.png", "tornado.png", "trajectory.csv")


def heuristic_label(fraction: float) -> str:
    """``25 % heuristic`` for a fraction of 0.25."""
    return f"{100.0 * fraction:.3g} % heuristic"


def solver_info(search: SearchResult, labels: tuple[str, ...]) -> dict[str, Any]:
    """The NLP's outcome: the best start's status, and every start."""
    best = search.best
    return {
        "name": "ipopt (L-BFGS), single shooting, CVODES adjoint sensitivities",
        "status": best.status,
        "iterations": best.iterations,
        "starts": len(search.starts),
        "starts_at_best": search.n_at_best,
        "failed_starts": search.n_failed,
        "same_optimum_tolerance_m": search.tolerance,
        "per_start": [{"start": r.start.label, "value_m": r.value, "success": r.success,
                       "status": r.status, "iterations": r.iterations, "entries_solved": r.rounds,
                       "active": labels[r.entry], "seconds": r.seconds}
                      for r in search.starts],
    }


def active_bounds(box: UncertainBox, best: StartResult) -> dict[str, Any]:
    """Which bound each parameter of the worst case sits on, and IPOPT's multiplier."""
    lam = best.solution.lam_theta if best.solution is not None else np.zeros(len(box))
    out = {}
    for j, n in enumerate(box.names):
        span = box.upper[j] - box.lower[j]
        at = ("fixed" if span <= 0 else "lower" if best.theta[j] - box.lower[j] <= 1e-6 * span
              else "upper" if box.upper[j] - best.theta[j] <= 1e-6 * span else "interior")
        out[n] = {"value": float(best.theta[j]), "bound": at, "lam_x": float(lam[j])}
    return out


def sensitivity_entries(sens: Sensitivity, box: UncertainBox) -> dict[str, Any]:
    """Derivative of the metric by parameter, and its effect over half the range."""
    g = sens.gradient
    return {
        "metric_m": sens.value,
        "active": {"strapon": sens.strapon, "t_s": sens.active.t},
        "gradient_m_per_unit": dict(zip(box.names, g.tolist(), strict=True)),
        "effect_of_half_range_m": dict(zip(box.names, (0.5 * g * (box.upper - box.lower))
                                           .tolist(), strict=True)),
    }


def margin_entries(margin: ContinuationMargin, ends: tuple[MarginEnd, ...],
                   parameters: tuple[str, ...]) -> dict[str, Any]:
    """Margin entries (``parameters``: the box's names), with both ends of the bracket as
    re-simulated by the study."""
    out = margin.as_dict(parameters)
    for end in ends:
        if end.trajectory is None:
            out[end.key]["verified_min_clearance_m"] = None
            out[end.key]["verification_note"] = end.note
            continue
        traj, hm = end.trajectory, end.hazard
        out[end.key].update({
            "verified_min_clearance_m": hm.min_clearance_m,
            "verified_grid_min_clearance_m": min(b.grid_min_clearance_m for b in hm.bodies),
            "verified_collision": hm.collision,
            "verified_verdict": hm.verdict,
            "verified_reason": hm.reason,
            "max_abs_beta_deg": _max_abs_beta_deg(traj),
        })
    return out


def _max_abs_beta_deg(traj: Any) -> dict[str, float]:
    """Each strap-on's largest |beta| over the whole run [deg] (those with an aero output)."""
    out = {}
    for s in traj.model.strapon_names:
        key = names.output(s, "beta")
        if key in traj.model.output_table.names:
            out[s] = float(np.degrees(np.max(np.abs(np.asarray(traj[key])))))
    return out


def earliest_contact_entries(e: EarliestContact, box: UncertainBox) -> dict[str, Any]:
    """The second objective on the floor: the earliest first contact and its check."""
    failing = [c for c in e.hazard.contacts if c.failure] if e.hazard is not None else []
    first = min(failing, key=lambda c: c.t_s).as_summary() if failing else None
    best = e.search.best
    return {
        "earliest_contact_s": e.t_s,
        "search_t_s": e.search_t_s,
        "verified": e.verified,
        "tolerance_s": e.tolerance_s,
        "note": e.note,
        "strapon": e.strapon,
        "contact": first,
        "multipliers": dict(zip(box.names, np.asarray(e.theta).tolist(), strict=True)),
        "at_points_s": dict(e.by_point),
        "points_evaluated": e.n_points,
        "definition": "earliest first contact with the core over the box: grid form (chord "
                      "zero of the clearance's first sign change) minimised, verified as the "
                      "hazard metric's t_first_failure_s of a tight-tolerance re-simulation "
                      "(within tolerance_s, one output interval)",
        "method": "every corner and sample point of the checks, the nominal, heuristic and "
                  "worst points; IPOPT (active-entry multistart) from the earliest ones",
        "solver": {"status": best.status, "iterations": best.iterations,
                   "starts": [{"start": r.start.label, "t_s": r.value, "status": r.status,
                               "success": r.success} for r in e.search.starts]},
    }


DEFINITIONS = {
    "min_clearance_m": "hazard metric (grid form): min over the strap-ons of the minimum "
                       "clearance to the core from the end of the spring stroke until clear",
    "clearance_at_clear_m": "hazard metric (grid form): min over the strap-ons of the "
                            "clearance to the core when the strap-on is clear",
    "window": "min over output times in analysis.window of the clearance to the core",
}


def _metric_entries(r: WorstCaseResult) -> dict[str, Any]:
    window = getattr(r.metric, "window", None)
    return {"objective": r.objective, "window_s": list(window) if window else None,
            "strapons": list(r.strapons), "definition": DEFINITIONS.get(r.objective, ""),
            "active_strapon": r.strapon_of(r.verified), "active_t_s": r.verified.t}


def _head(r: WorstCaseResult) -> dict[str, Any]:
    """The contract keys (collision, verdict, min_clearance_m, bodies, definitions): the
    hazard metric of the verified worst point."""
    return r.hazard["worst"].as_summary()


def status_entries(r: WorstCaseResult) -> dict[str, Any]:
    """``status`` (what the box minimum is), its reason and, on the floor or a colliding
    nominal, the earliest first contact over the box."""
    e = r.earliest_contact
    return {"status": r.status, "status_reason": r.status_reason,
            "earliest_contact_s": e.t_s if e is not None else None,
            "earliest_contact": (earliest_contact_entries(e, r.box) if e is not None
                                 else None)}


def summary_entries(r: WorstCaseResult) -> dict[str, Any]:
    """The summary.json entries of the study (head keys aside)."""
    box = r.box
    by_name = lambda theta: dict(zip(box.names, np.asarray(theta).tolist(), strict=True))  # noqa: E731
    corners = ({"exhaustive": r.corners.exhaustive, "varied": list(r.corners.varied)}
               if r.corners.n else {})
    return {
        **_head(r),
        **status_entries(r),
        "hazard": {k: h.as_summary() for k, h in r.hazard.items()},
        "aero_validity": {k: dict(v) for k, v in r.validity.items()},
        "worst_min_clearance_m": r.worst_value,
        "verified_min_clearance_m": r.verified.value,
        "nominal_min_clearance_m": r.nominal_value.value,
        "heuristic_min_clearance_m": r.heuristic_value.value,
        "corners_min_clearance_m": r.corners.value,
        "sampled_min_clearance_m": r.samples.value,
        "multipliers": by_name(r.theta_worst),
        "heuristic_multipliers": by_name(r.theta_heuristic),
        "metric": _metric_entries(r),
        "box": {n: [float(lo), float(hi)] for n, lo, hi in zip(box.names, box.lower, box.upper,
                                                                strict=True)},
        "corners": {**corners, "n": r.corners.n, "search_settings": True},
        "samples": {"n": r.samples.n, "design": "Latin hypercube", "seed": r.samples.seed},
        "solver": solver_info(r.search, r.entry_labels),
        "active_bounds": active_bounds(box, r.search.best),
        "sensitivities": {"nominal": sensitivity_entries(r.sensitivity_nominal, box),
                          "worst_case": sensitivity_entries(r.sensitivity_worst, box)},
        "robustness_margin": (margin_entries(r.margin, r.margin_ends, box.names)
                              if r.margin else None),
        "robustness_margin_note": r.margin_note,
        "integrator": {"search": r.search_settings.as_dict(),
                       "verification": r.verify_settings.as_dict()},
        "timings_s": dict(r.timings_s),
        "warnings": list(r.warnings),
    }


def write_worst_case(result: WorstCaseResult, folder: Path) -> dict[str, Any]:
    """Figures, the tornado chart and the worst-case trajectory; the summary entries."""
    name = result.problem_name
    runs = {"nominal": result.nominal, heuristic_label(result.fraction): result.heuristic,
            "worst case": result.worst}
    figures.lateral_gap(runs, folder / "lateral_gap.png", f"{name}: worst case")
    figures.trace(runs, folder / "trace.png", title=f"{name}: worst case")
    box = result.box
    panels = {label: panel_from_gradient(s.value, box.names, s.gradient, s.theta, box.lower,
                                         box.upper)
              for label, s in (("at nominal", result.sensitivity_nominal),
                               ("at the worst case", result.sensitivity_worst))}
    tornado(panels, folder / "tornado.png", f"{name}: sensitivity of the clearance "
            "metric (AD derivative x distance to each bound)")
    write_trajectory_csv(folder / "trajectory.csv", result.worst)
    return {**summary_entries(result), "files": list(FILES)}


def _margin_lines(result: WorstCaseResult) -> list[str]:
    margin = result.margin
    if margin is None:
        if result.margin_note:
            return [f"robustness margin: {result.margin_note}"]
        return ["robustness margin: not computed"]
    if margin.nominal_collides:
        return [f"robustness margin: {result.margin_note}" if result.margin_note else
                "robustness margin: none (the nominal case already collides: no widening "
                "of the aero box is collision-free)"]
    s = margin.margin
    line = (f"robustness margin: s = {s:.3f} (every aero multiplier in [{1 - s:.3f}, "
            f"{1 + s:.3f}] keeps every strap-on off the core)")
    lines = [line]
    worst = result.hazard["worst"]
    if worst.collision and worst.min_clearance_m > 0.0:
        lines.append("  the margin is on the clearance to the core; the verdict at the worst "
                     f"case is a collision all the same: {worst.reason}")
    if not margin.bounded:
        return [*lines, f"  no failure found up to s_max = {margin.s_max:g}"]
    hit = margin.at_collision
    why = hit.reason if hit is not None else ""
    return [*lines, f"  a collision first becomes possible by s = {margin.s_collision:.3f}: "
            f"{why}" + (f" ({hit.lowest_varying_at})" if hit is not None and
                        hit.lowest_varying_at else "")]


def _hazard_lines(result: WorstCaseResult) -> list[str]:
    """The verdict of each case (hazard metric of its accurate run), one line each."""
    return [f"  {case}: {verdict(hz.as_summary())}; {hz.reason}"
            for case, hz in result.hazard.items()]


def _status_lines(result: WorstCaseResult) -> list[str]:
    lines = [f"status: {result.status}" + (f" ({result.status_reason})"
                                           if result.status_reason else "")]
    e = result.earliest_contact
    if e is None:
        return lines
    if e.verified:
        lines.append(f"earliest first contact over the box: {e.t_s:.4f} s ({e.strapon} hits "
                     f"the core; the search's {e.search_t_s:.4f} s verified by re-simulation "
                     f"within {e.tolerance_s:g} s; multipliers in summary.json)")
    else:
        lines.append(f"earliest first contact over the box: {e.note}")
    return lines


def console_worst_case(result: WorstCaseResult) -> list[str]:
    """The answer in a few lines: the verdict of the worst case (its partners named), the
    status, the search against nominal and heuristic, the margin."""
    head = _head(result)
    v, window = result.verified, getattr(result.metric, "window", None)
    where = (f"minimum clearance over {window[0]:g}-{window[1]:g} s" if window
             else "clearance when clear" if result.objective == "clearance_at_clear_m"
             else "minimum clearance from release until clear")
    heur = result.heuristic_value.value
    lines = [f"worst case {result.problem_name}: {verdict(head)}", *clearance_lines(head)]
    lines += _status_lines(result)
    lines += [
        f"search: {v.value:.4f} m, {result.strapon_of(v)} clearance to the core at "
        f"t = {v.t:.3f} s (metric: {where}; verified at tight tolerance)",
        f"  nominal {result.nominal_value.value:.4f} m; {heuristic_label(result.fraction)} "
        f"{heur:.4f} m (the worst case is {1e3 * (heur - v.value):.3f} mm lower)",
    ]
    lines += _hazard_lines(result)
    checks = [f"{label} {c.value:.4f} m" for label, c in
              ((f"best of {result.corners.n} corners", result.corners),
               (f"best of {result.samples.n} samples", result.samples)) if c.value is not None]
    if checks:
        lines.append("  checks at search tolerance: " + "; ".join(checks))
    lines += _margin_lines(result)
    lines += [f"  warning: {w}" for w in result.warnings]
    return lines
