"""Equivalents of the paper's Figs. 3-5 and the Table 1 check table.

Fig. 3: free-body side-force coefficient against sideslip; Fig. 4: free-body
yawing-moment coefficient; Fig. 5: the aerodynamic model at zero gap
(free body + interference = total) against vehicle incidence, with Table 1's
points: the calibration column (filled, reproduced by construction) and the
check column (open: the test of the model).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from matplotlib.figure import Figure

from sepcasadi.model.aero.curves import AeroCurves

COLOR = {"leeward": "C0", "windward": "C3"}
LABEL = {"C_S": "side force C_S (+ away from core)", "C_YM": "yawing moment C_YM (+ nose opening)"}


def _color(name: str, i: int) -> str:
    return COLOR.get(name, f"C{i}")


def free_body_figure(curves: AeroCurves, coefficient: str, path: Path, title: str) -> None:
    """Fig. 3 (``C_S``) or Fig. 4 (``C_YM``) equivalent."""
    fig = Figure(figsize=(6.5, 4.2))
    ax = fig.add_subplot()
    for i, (name, c) in enumerate(curves.strapons.items()):
        y = c.C_SF if coefficient == "C_S" else c.C_YMF
        ax.plot(c.beta_deg, y, color=_color(name, i), label=name)
        if c.data_range_deg is not None:
            ax.axvspan(*c.data_range_deg, color=_color(name, i), alpha=0.08)
        for row in curves.rows:
            if row["strapon"] == name and row["coefficient"] == coefficient:
                ax.plot(row["beta_deg"], row["free_body"], "o", color=_color(name, i),
                        mfc="white" if row["role"] != "calibration" else _color(name, i))
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set_xlabel("strap-on sideslip beta [deg] (+: cross-flow towards the core)")
    ax.set_ylabel(f"free-body {LABEL[coefficient]}")
    ax.set_title(title, fontsize=10)
    ax.text(0.01, 0.02, f"form: {curves.form}; shaded: range of the data; beyond: large-angle"
            " form. Dots: the test incidences (filled: calibration)", transform=ax.transAxes,
            fontsize=7)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def model_figure(curves: AeroCurves, path: Path, title: str, note: str | None = None) -> None:
    """Fig. 5 equivalent: zero-gap model against incidence, Table 1 points.

    ``note`` (e.g. that the check column was fitted) is printed under the key.
    """
    fig = Figure(figsize=(11, 4.4))
    axes = fig.subplots(1, 2)
    for ax, coef in zip(axes, ("C_S", "C_YM"), strict=True):
        for i, (name, c) in enumerate(curves.strapons.items()):
            col = _color(name, i)
            ax.plot(c.incidence_deg, c.model[coef], color=col, label=f"{name}: model")
            ax.plot(c.incidence_deg, c.free_body[coef], color=col, ls="--", lw=0.9,
                    label=f"{name}: free body")
            ax.axhline(c.interference[coef], color=col, ls=":", lw=0.9,
                       label=f"{name}: interference (zero gap)")
            for inc, role, avg_s, avg_ym, values in c.tests:
                avg = avg_s if coef == "C_S" else avg_ym
                half = len(values) // 2
                singles = values[:half] if coef == "C_S" else values[half:]
                ax.plot([inc] * len(singles), singles, ".", color=col, alpha=0.5)
                ax.plot(inc, avg, "s", color=col, ms=7,
                        mfc=col if role == "calibration" else "white")
        ax.set_xlabel("vehicle angle of attack [deg]")
        ax.set_ylabel(LABEL[coef] + ", zero gap")
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=7)
    fig.suptitle(title, fontsize=10)
    fig.text(0.01, 0.035, "squares: Table 1 averages (filled: calibration column, open: "
             "check or fitted); dots: the individual test values", fontsize=7)
    if note:
        fig.text(0.01, 0.008, f"NOTE: {note}", fontsize=7, color="C3")
    fig.tight_layout(rect=(0, 0.06, 1, 0.95))
    fig.savefig(path, dpi=120)


def write_aero_figures(curves: AeroCurves, folder: Path, name: str,
                       note: str | None = None) -> dict[str, Any]:
    """Figs. 3-5 equivalents into ``folder``; returns ``table1_check`` and the file names.

    ``note`` goes under Fig. 5 (e.g. that the check column was fitted).
    """
    files = {"fig03_free_body_side_force.png": "C_S", "fig04_free_body_yawing_moment.png": "C_YM"}
    for fname, coef in files.items():
        fig_no = "3" if coef == "C_S" else "4"
        free_body_figure(curves, coef, folder / fname,
                         f"{name}: free-body {coef} against sideslip (cf. paper Fig. {fig_no})")
    fitted = any(r["role"] == "fitted" for r in curves.rows)
    suffix = " (4 deg column fitted: no independent check)" if fitted else ""
    model_figure(curves, folder / "fig05_aero_model.png",
                 f"{name}: aerodynamic model at zero gap vs Table 1 (cf. paper Fig. 5)"
                 f"{suffix}", note if fitted else None)
    return {"table1_check": [dict(r) for r in curves.rows],
            "aero_figures": [*files, "fig05_aero_model.png"]}


def console_table1_check(rows) -> list[str]:
    """Table 1 check as text lines: model vs test and the difference."""
    lines = ["strap-on  coef  inc[deg]  free body  interf.   model    test    diff   role"]
    for r in rows:
        lines.append(f"{r['strapon']:9s} {r['coefficient']:5s} {r['incidence_deg']:6.1f}  "
                     f"{r['free_body']:+8.3f}  {r['interference']:+7.3f}  {r['model']:+7.3f}  "
                     f"{r['test']:+6.3f}  {r['difference']:+6.3f}  {r['role']}")
    return lines
