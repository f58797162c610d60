"""Files and console lines of the paper study (:mod:`sepcasadi.studies.paper`).

Figures 6-8 are the nominal run, 9-11 the adverse case with nominal overlaid;
labels carry the problem's aero fraction and strap-on names.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from sepcasadi.report import figures
from sepcasadi.report.aero_figures import console_table1_check, write_aero_figures
from sepcasadi.report.assumptions import FILE as ASSUMPTIONS_FILE
from sepcasadi.report.assumptions import console_ledger, write_assumptions
from sepcasadi.report.console import body_line, verdict, warning_lines
from sepcasadi.report.nominal import beta_line, headline_entries
from sepcasadi.report.writer import write_trajectory_csv
from sepcasadi.studies.paper import ADVERSE, NOMINAL, PaperResult


def write_paper_figures(result: PaperResult, folder: Path) -> list[str]:
    """Figs. 6-11 and the attitude of both cases; the file names."""
    name, label, beta = result.problem.name, result.label, beta_line(result.problem)
    nominal = {NOMINAL: result.nominal}
    both = {label: result.adverse, NOMINAL: result.nominal}
    drawn = {
        "fig06_lateral_gap.png": lambda p: figures.lateral_gap(
            nominal, p, f"{name}: predicted lateral-gap build-up (cf. paper Fig. 6)"),
        "fig07_sideslip.png": lambda p: figures.sideslip(
            nominal, p, beta, title=f"{name}: sideslip-angle development (cf. Fig. 7)"),
        "fig08_trace.png": lambda p: figures.trace(
            nominal, p, title=f"{name}: trace of separating strap-ons (cf. Fig. 8)"),
        "fig09_lateral_gap_adverse.png": lambda p: figures.lateral_gap(
            both, p, f"{name}: lateral gap, {label} aero vs nominal (cf. Fig. 9)"),
        "fig10_sideslip_adverse.png": lambda p: figures.sideslip(
            both, p, beta, title=f"{name}: sideslip, {label} vs nominal (cf. Fig. 10)"),
        "fig11_trace_adverse.png": lambda p: figures.trace(
            both, p, title=f"{name}: trace, {label} vs nominal (cf. Fig. 11)"),
        "attitude_adverse.png": lambda p: figures.attitude(
            both, p, f"{name}: attitude, {label} vs nominal"),
    }
    for file, draw in drawn.items():
        draw(folder / file)
    return list(drawn)


def _headline(result: PaperResult, case: str) -> dict[str, Any]:
    return headline_entries(result.hazard[case], result.clearance[case])


def write_paper(result: PaperResult, folder: Path) -> dict[str, Any]:
    """Figures, both trajectories as CSV; the summary entries.

    The top-level clearance entries (``collision``, ``min_clearance_m``,
    ``bodies``) are the adverse case's; ``nominal`` holds the nominal run's.
    """
    files = write_paper_figures(result, folder)
    aero = (write_aero_figures(result.aero, folder, result.problem.name,
                               result.findings.get("table1_check_note"))
            if result.aero else {})
    files += list(aero.get("aero_figures", []))
    write_trajectory_csv(folder / "trajectory_nominal.csv", result.nominal)
    write_trajectory_csv(folder / "trajectory_adverse.csv", result.adverse)
    files += ["trajectory_nominal.csv", "trajectory_adverse.csv", "summary.json"]
    ledger = {}
    if result.ledger is not None:
        ledger = {"assumptions": write_assumptions(result.ledger, folder, result.reading)["table"]}
        files.append(ASSUMPTIONS_FILE)
    return {
        **_headline(result, ADVERSE),
        "nominal": _headline(result, NOMINAL),
        "aero_fraction": result.fraction,
        "aero_reading": result.reading,
        "analysis_window_s": list(result.window_s),
        "window_min_clearance_m": {k: dict(v) for k, v in result.window_min_clearance_m.items()},
        "heuristic_multipliers": result.case.as_dict(),
        "heuristic_rule": result.case.rule,
        "adverse_directions": [dict(r) for r in result.directions],
        "direction_disagreements": list(result.case.disagreements()),
        **aero,
        "findings": dict(result.findings),
        **ledger,
        "warnings": list(result.warnings),
        "files": sorted(files),
    }


def console_paper(result: PaperResult) -> list[str]:
    """Per case the verdict, per strap-on its clearance metric and the window minimum."""
    t0, t1 = result.window_s
    lines = [f"heuristic {result.problem.name}: nominal and {result.label} aerodynamics"]
    for key, label in ((NOMINAL, NOMINAL), (ADVERSE, result.label)):
        summary = _headline(result, key)
        lines.append(f"  {label}: {verdict(summary)}")
        for name, body in summary["bodies"].items():
            window = result.window_min_clearance_m[key][name]
            lines.append(f"    {body_line(name, body)}; min over {t0:g}-{t1:g} s "
                         f"{window:.4f} m")
    slow = result.findings["slowest_gap_build_up"]
    lines.append(f"  slowest gap build-up (nominal): {slow}")
    lines.append(f"  adverse directions: {result.case.rule}")
    for name in result.case.disagreements():
        lines.append(f"  paper's rule and AD sign disagree on {name} (the paper's rule used)")
    lines.append(f"  aero reading: {result.reading}")
    if result.aero is not None:
        lines += ["  Table 1 check (zero gap):"]
        lines += [f"    {line}" for line in console_table1_check(result.aero.rows)]
        note = result.findings.get("table1_check_note")
        if note and not result.findings.get("table1_check_independent", True):
            lines.append(f"    note: {note}")
    if result.ledger is not None:
        lines += [f"  {line}" for line in console_ledger(result.ledger)]
    return lines + warning_lines(result.warnings)
