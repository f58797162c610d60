"""Files and console lines of the critical-slope study (``studies/critical_slope.py``)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from sepcasadi.report.console import clearance_lines, verdict
from sepcasadi.studies.critical_slope import CASES, CriticalSlopeResult, SlopeSweep

LABEL = {"C_YM": "free-body yawing-moment slope dC_YMF/dbeta [1/rad]",
         "C_S": "free-body side-force slope dC_SF/dbeta [1/rad]"}
KEY = {"C_YM": "critical_yawing_moment_slope_per_rad",
       "C_S": "critical_side_force_slope_per_rad"}
STYLE = {"nominal": {"color": "C0", "ls": "-"}, "adverse": {"color": "C3", "ls": "--"}}


def _none(v: float | None) -> float | None:
    return None if v is None or not math.isfinite(v) else float(v)


def _summary_of(sw: SlopeSweep) -> dict[str, Any]:
    return {
        "critical": {c: _none(sw.critical[c]) for c in CASES},
        "default_free_body_slope_per_rad": sw.default_slope,
        "two_column_fit_slope_per_rad": sw.two_column_slope,
        "sweep": {"slope_per_rad": sw.slopes.tolist(),
                  **{f"min_clearance_m_{c}": [_none(v) for v in sw.metric[c]] for c in CASES},
                  **{f"collision_{c}": list(sw.collision.get(c, ())) for c in CASES}},
        "notes": list(sw.notes),
    }


def summary_entries(result: CriticalSlopeResult) -> dict[str, Any]:
    """The summary.json entries (besides the CLI's head keys)."""
    hz = result.default_hazard
    out: dict[str, Any] = {
        # the contract keys are the nominal case's (the default data as the file gives it),
        # its hazard metric's one verdict
        **hz["nominal"].as_summary(),
        "free_body_form": result.free_body_form,
        "metric": "hazard metric min_clearance_m: minimum strap-on-to-core clearance from "
                  "the end of the spring stroke until clear, over all strap-ons [m]; a "
                  "critical slope is where the hazard metric's verdict changes",
        "by_case": {c: hz[c].as_summary() for c in CASES},
    }
    for coef, sw in result.sweeps.items():
        out[KEY[coef]] = _none(sw.critical["nominal"])
        out[f"{KEY[coef]}_by_case"] = {c: _none(sw.critical[c]) for c in CASES}
    out["default_free_body_slopes_per_rad"] = {
        coef: sw.default_slope for coef, sw in result.sweeps.items()}
    out["two_column_fit_slopes_per_rad"] = {
        coef: sw.two_column_slope for coef, sw in result.sweeps.items()}
    for coef, sw in result.sweeps.items():
        out[f"{coef}_sweep"] = _summary_of(sw)
    return out


def _panel(ax, sw: SlopeSweep, result: CriticalSlopeResult) -> None:
    for case in CASES:
        ax.plot(sw.slopes, sw.metric[case], marker="o", ms=3, label=f"{case} (paper's rule)"
                if case == "adverse" else case, **STYLE[case])
        crit = sw.critical[case]
        if crit is not None:
            ax.axvline(crit, color=STYLE[case]["color"], lw=0.8, ls=":")
            ax.annotate(f"critical {crit:.2f}", (crit, 0.0), xytext=(3, 6),
                        textcoords="offset points", fontsize=7, color=STYLE[case]["color"])
    ax.axhline(0.0, color="k", lw=0.8)
    found = [v for v in sw.critical.values() if v is not None]
    if len(found) == len(CASES):
        ax.axvspan(max(found), sw.slopes[-1], color="green", alpha=0.07,
                   label="consistent with the paper's verdict")
    marks = [(np.mean(list(sw.default_slope.values())), "default data "
              f"({result.free_body_form})", "k")]
    marks += [(v, f"two-column fit, {s}", "grey") for s, v in sw.two_column_slope.items()]
    for x, text, color in marks:
        ax.plot([x], [0.0], marker="v", color=color, ms=8, ls="none")
        ax.annotate(text, (x, 0.0), xytext=(0, -22), textcoords="offset points",
                    fontsize=7, rotation=90, ha="center", va="top", color=color)
    ax.set_xlabel(LABEL[sw.coefficient])
    ax.set_ylabel("min clearance after spring release [m]")
    ax.grid(True, alpha=0.3)


def figure(result: CriticalSlopeResult, path: Path, title: str = "") -> None:
    """Minimum clearance against each free-body slope, the paper's findings marked."""
    fig = Figure(figsize=(12, 4.8))
    axes = fig.subplots(1, len(result.sweeps))
    for ax, sw in zip(np.atleast_1d(axes), result.sweeps.values(), strict=True):
        _panel(ax, sw, result)
    np.atleast_1d(axes)[0].legend(fontsize=8, loc="lower right")
    fig.suptitle(title or "Critical free-body slope: clearance against slope")
    fig.text(0.01, 0.01, "Paper: collision-free nominal and 25 % adverse (its free-body data, "
             "Figs. 3-4, unprinted): under this model its slopes lie where both curves are "
             "above zero. Other slope held at the default data's value.", fontsize=7)
    fig.tight_layout(rect=(0, 0.04, 1, 0.95))
    fig.savefig(path, dpi=120)


def write_critical_slope(result: CriticalSlopeResult, folder: Path) -> dict[str, Any]:
    """Write the figure; return the summary entries."""
    figure(result, folder / "critical_slope.png")
    entries = summary_entries(result)
    entries["files"] = ["critical_slope.png", "summary.json"]
    return entries


def console_critical_slope(result: CriticalSlopeResult) -> list[str]:
    """The answer in a few lines: each case's verdict (partners named), the slopes."""
    lines = [f"free-body data: {result.free_body_form}"]
    for c in CASES:
        head = result.default_hazard[c].as_summary()
        lines += [f"  {c}: {verdict(head)}", *clearance_lines(head, "    ")]
    for coef, sw in result.sweeps.items():
        crit = ", ".join(f"{c} {sw.critical[c]:+.2f}" if sw.critical[c] is not None
                         else f"{c} none in range" for c in CASES)
        default = ", ".join(f"{s} {v:+.2f}" for s, v in sw.default_slope.items())
        lines.append(f"critical {coef} slope [1/rad]: {crit} (default data: {default})")
    return lines
