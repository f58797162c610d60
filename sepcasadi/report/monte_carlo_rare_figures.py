"""Figures of the rare-failure estimate: the failure modes (beta, share of the weighted
failures) and the design point on the clearance-against-parameter plot."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from sepcasadi.studies.monte_carlo import MonteCarloResult
from sepcasadi.studies.monte_carlo_importance import ImportanceResult

N_PARAMS = 3


def failure_modes_figure(imp: ImportanceResult) -> Figure:
    """Per mode: FORM's beta (unreachable and failed modes labelled) and its share of the
    weighted failures of the importance samples."""
    modes = imp.form.modes
    labels = [m.mode.name for m in modes]
    fig = Figure(figsize=(9.0, 3.8))
    ax = fig.add_subplot(1, 2, 1)
    y = np.arange(len(modes))
    beta = [m.beta if m.beta is not None else 0.0 for m in modes]
    ax.barh(y, beta, color="C0")
    for k, m in enumerate(modes):
        if m.beta is None:
            ax.text(0.1, k, "unreachable" if m.unreachable else "no design point (NLP failed)",
                    va="center", fontsize=8, color="C3")
        else:
            ax.text(m.beta, k, f" {m.beta:.2f}", va="center", fontsize=8)
    ax.set_yticks(y, labels, fontsize=8)
    ax.set_xlabel("FORM reliability index beta")
    ax2 = fig.add_subplot(1, 2, 2)
    shares = imp.estimate.mode_shares
    names = sorted(shares) or ["(no failure)"]
    ax2.barh(np.arange(len(names)), [shares.get(n, 0.0) for n in names], color="C1")
    ax2.set_yticks(np.arange(len(names)), names, fontsize=8)
    ax2.set_xlim(0, 1)
    ax2.set_xlabel("share of the weighted failures")
    e = imp.estimate
    fig.suptitle(f"importance sampling: p = {e.p:.3g}, ESS of failures {e.ess_failures:.1f}"
                 + ("" if e.reliable else " (NOT reliable)"), fontsize=9)
    fig.tight_layout()
    return fig


def design_point_figure(result: MonteCarloResult, imp: ImportanceResult) -> Figure | None:
    """Clearance against the parameters the best design point moves most (largest |u|),
    plain samples as dots, the design point as a star on the requirement (None: no
    design point)."""
    points = imp.form.design_points
    if not points:
        return None
    best = points[0]
    order = np.argsort(-np.abs(best.u))
    chosen = []
    for k in order[:N_PARAMS]:
        j = result.entry_of.index(int(k))  # the entry's first parameter
        chosen.append((result.names[j], float(best.u[k])))
    fig = Figure(figsize=(4.2 * len(chosen), 4.0))
    for i, (name, u) in enumerate(chosen):
        ax = fig.add_subplot(1, len(chosen), i + 1)
        j = result.names.index(name)
        ax.plot(result.values[:, j], result.clearance, ".", ms=2, alpha=0.5, label="samples")
        ax.axhline(result.requirement_m, color="C3", lw=1.0)
        ax.plot([best.values[name]], [result.requirement_m], "*", ms=14, color="C3",
                label=f"design point ({best.mode.name})")
        ax.set_xlabel(name.split(".", 1)[-1], fontsize=8)
        ax.set_ylabel("min clearance [m]")
        ax.set_title(f"u* = {u:+.2f}", fontsize=9)
        if i == 0:
            ax.legend(fontsize=7)
    fig.suptitle(f"{best.mode.name}: beta {best.beta:.2f}, {'/'.join(best.parts or ())} at "
                 f"{best.t_s:.3f} s", fontsize=9)
    fig.tight_layout()
    return fig


def write_rare_figures(result: MonteCarloResult, folder: Path) -> list[str]:
    """failure_modes.png and design_point.png when importance sampling ran; their names."""
    imp = result.importance
    if imp is None:
        return []
    failure_modes_figure(imp).savefig(folder / "failure_modes.png", dpi=120)
    fig = design_point_figure(result, imp)
    if fig is None:
        return ["failure_modes.png"]
    fig.savefig(folder / "design_point.png", dpi=120)
    return ["failure_modes.png", "design_point.png"]
