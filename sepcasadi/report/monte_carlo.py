"""Files and console lines of a Monte Carlo result (it only reads the result)."""

from __future__ import annotations

import csv
import math
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from sepcasadi.report.monte_carlo_importance import (
    console_lines,
    estimate_summary,
    importance_summary,
    subset_summary,
)
from sepcasadi.report.monte_carlo_rare_figures import write_rare_figures
from sepcasadi.runtime.verdict import CORE_CONTACT, PAIR_AFTER_CLEAR, PAIR_BEFORE_CLEAR
from sepcasadi.studies.monte_carlo import MonteCarloResult
from sepcasadi.studies.monte_carlo_verdict import FAILED, NONE, REQUIREMENT

N_SCATTER = 3


def _num(x: float) -> str:
    return "" if not math.isfinite(x) else repr(float(x))


def _samples_head(result: MonteCarloResult) -> list[str]:
    """Column names with units, ``name [unit]`` as in trajectory.csv (``-``: none, text)."""
    head = ["sample [-]", *(f"{n} [{u}]" for n, u in zip(result.names, result.units,
                                                         strict=True))]
    for s in result.strapons:
        head += [f"{s}.min_clearance_m [m]", f"{s}.t_min_clearance_s [s]", f"{s}.parts [-]",
                 f"{s}.t_clear_s [s]", f"{s}.t_core_contact_s [s]",
                 f"{s}.t_first_contact_s [s]", f"{s}.first_contact_partner [-]",
                 f"{s}.collision [-]", f"{s}.verdict [-]", f"{s}.failure_class [-]"]
    for a, b in result.pairs:
        pair = f"{result.strapons[a]}-{result.strapons[b]}"
        head += [f"{pair}.t_contact_s [s]", f"{pair}.contact_class [-]"]
    return head + ["verdict [-]", "failure_class [-]", "fails [-]", "failed [-]"]


def write_samples_csv(result: MonteCarloResult, path: Path) -> None:
    """One row per sample: index, dispersed values, the hazard metric and verdict, flags.

    Headers carry units (``name [unit]``, as trajectory.csv). Per strap-on
    ``<s>.min_clearance_m``, ``<s>.t_min_clearance_s``, ``<s>.parts``
    (strap-on feature/core feature), ``<s>.t_clear_s`` (empty: never),
    ``<s>.t_core_contact_s`` (empty: no contact with the core),
    ``<s>.t_first_contact_s`` and ``<s>.first_contact_partner`` (``core`` or
    the other strap-on; empty: no contact), ``<s>.collision`` (a failure-class
    contact), ``<s>.verdict`` and ``<s>.failure_class``; per pair ``<a>-<b>.t_contact_s`` and
    ``<a>-<b>.contact_class`` (``pair_before_clear`` / ``pair_after_clear``;
    empty: none); then the sample's ``verdict`` (clear, collision,
    below_requirement, failed), ``failure_class`` (none, core,
    pair_before_clear, pair_after_clear, requirement, failed), ``fails`` and
    ``failed`` (the integrator's message, empty if none).
    """
    v = result.verdict
    with path.open("w", newline="", encoding="utf-8") as fh:
        out = csv.writer(fh)
        out.writerow(_samples_head(result))
        for r in range(len(result.index)):
            row: list[Any] = [int(result.index[r]), *(repr(float(x)) for x in result.values[r])]
            for j in range(len(result.strapons)):
                row += [_num(result.clearance_by_strapon[r, j]),
                        _num(result.t_clearance_by_strapon[r, j]), result.parts[r][j],
                        _num(result.t_clear_by_strapon[r, j]),
                        _num(result.t_core_contact_by_strapon[r, j]),
                        _num(v.t_contact[r, j]), v.partner[r, j],
                        bool(v.collision[r, j]), v.strapon_verdict[r, j],
                        v.strapon_class[r, j]]
            for k in range(len(result.pairs)):
                row += [_num(result.t_pair_contact[r, k]), v.pair_class[r, k]]
            row += [v.verdict[r], v.failure_class[r], bool(v.fails[r]), result.failed[r] or ""]
            out.writerow(row)


def _finite(x: float) -> float | None:
    return x if math.isfinite(x) else None


def _by_class(st: Any) -> dict[str, Any]:
    return {k: {"count": c.count, "p": c.p, "ci95": list(c.ci95), "upper95": c.upper95}
            for k, c in st.failures_by_class.items()}


def monte_carlo_summary(result: MonteCarloResult) -> dict[str, Any]:
    """The summary.json entries of a Monte Carlo run (contract keys first)."""
    st = result.stats
    v = result.verdict
    bodies = {}
    for j, s in enumerate(result.strapons):
        col = result.clearance_by_strapon[:, j]
        k = int(np.nanargmin(col)) if np.isfinite(col).any() else 0
        bodies[s] = {"collision": bool(np.any(v.collision[:, j])),
                     "collisions": int(np.count_nonzero(v.collision[:, j])),
                     "failures_by_class": st.failures_by_class_by_strapon[s],
                     "pair_after_clear": st.pair_after_clear_by_strapon[s],
                     "min_clearance_m": _finite(float(col[k])),
                     "t_min_clearance_s": _finite(float(result.t_clearance_by_strapon[k, j])),
                     "parts": result.parts[k][j].split("/") if result.parts[k][j] else None,
                     "worst_sample": int(result.index[k])}
    return {
        "collision": st.collisions > 0,
        "min_clearance_m": _finite(st.clearance_quantiles_m["min"]),
        "bodies": bodies,
        "n": st.n, "n_requested": result.n_requested, "partial": result.partial,
        "seed": result.seed, "workers": result.workers, "execution": result.execution,
        "compile_s": result.compile_s,
        "trajectories_per_s": result.trajectories_per_s,
        "backend": result.backend, "integrator": result.settings.as_dict(),
        "accuracy_check": None if result.accuracy is None else result.accuracy.as_summary(),
        "requirement_m": result.requirement_m,
        "collisions": st.collisions,
        "failures_by_class": _by_class(st),
        "pair_after_clear": {"samples": st.pair_after_clear,
                             "failure": result.rules.pair_contact == "failure"},
        "failed_samples": sum(f is not None for f in result.failed),
        "p_collision": st.p_collision,
        "p_collision_ci95": list(st.p_collision_ci95),
        "p_collision_upper95": st.p_collision_upper95,
        "p_failure": estimate_summary(result.estimate),
        "importance_sampling": importance_summary(result.importance),
        "subset_simulation": subset_summary(result.subset),
        "clearance_quantiles_m": {k: _finite(v) for k, v in st.clearance_quantiles_m.items()},
        "influence_spearman": dict(st.influence),
        "dispersed_parameters": list(result.names),
        "definitions": dict(result.definitions),
    }


def _partial(result: MonteCarloResult) -> str:
    return (f" (PARTIAL: {result.stats.n} of {result.n_requested}, interrupted)"
            if result.partial else "")


#: Histogram colours: pass, then each failure class (studies.monte_carlo_verdict).
CLASS_COLOURS = {NONE: "C2", CORE_CONTACT: "C3", PAIR_BEFORE_CLEAR: "C1",
                 PAIR_AFTER_CLEAR: "C4", REQUIREMENT: "C5"}


def histogram_figure(result: MonteCarloResult) -> Figure:
    """Histogram of the per-sample clearance, stacked by failure class (pass in green).

    A failed integration has no clearance and is left out (counted in the title).
    """
    fig = Figure(figsize=(6.5, 4.2))
    ax = fig.add_subplot()
    fc = result.verdict.failure_class
    ok = np.isfinite(result.clearance)
    c = result.clearance[ok]
    bins = np.histogram_bin_edges(c, bins=min(60, max(10, int(np.sqrt(max(c.size, 1))))))
    data, labels, colours = [], [], []
    for k, colour in CLASS_COLOURS.items():
        sel = result.clearance[ok & (fc == k)]
        if sel.size:
            data.append(sel)
            labels.append(("pass" if k == NONE else f"fail: {k}") + f" ({sel.size})")
            colours.append(colour)
    if data:
        ax.hist(data, bins=bins, stacked=True, color=colours, label=labels, alpha=0.85)
    ax.axvline(result.requirement_m, color="k", lw=1.2, ls="--",
               label=f"requirement {result.requirement_m:g} m")
    ax.set_xlabel("min clearance over the strap-ons per sample (hazard metric) [m]")
    ax.set_ylabel("samples")
    failed = int(np.count_nonzero(fc == FAILED))
    ax.set_title(f"{result.problem_name}: {result.stats.n} samples, "
                 f"{result.stats.collisions} failing"
                 + (f" ({failed} failed integrations, not shown)" if failed else "")
                 + f"{_partial(result)}\n{result.stats.pair_after_clear} with a pair contact "
                 "after both are clear ("
                 + ("failures" if result.rules.pair_contact == "failure" else "not failures")
                 + ")", fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def influence_figure(result: MonteCarloResult) -> Figure:
    """Clearance against the most influential parameters (Spearman ranking), one per entry."""
    top, entries = [], set()
    for name, _ in result.stats.influence:  # one parameter per entry (a group shares a draw)
        k = result.entry_of[result.names.index(name)]
        if k not in entries and len(top) < N_SCATTER:
            entries.add(k)
            top.append(name)
    fig = Figure(figsize=(4.2 * max(1, len(top)), 4.0))
    for k, name in enumerate(top):
        ax = fig.add_subplot(1, max(1, len(top)), k + 1)
        j = result.names.index(name)
        ax.plot(result.values[:, j], result.clearance, ".", ms=2, alpha=0.5)
        ax.axhline(result.requirement_m, color="C3", lw=1.0)
        ax.set_xlabel(name.split(".", 1)[-1], fontsize=8)
        ax.set_ylabel("min clearance [m]")
        ax.set_title(f"rho = {dict(result.stats.influence)[name]:+.2f}", fontsize=9)
    if result.partial:
        fig.suptitle(f"PARTIAL run{_partial(result)}", fontsize=9, color="C3")
    fig.tight_layout()
    return fig


def write_monte_carlo(result: MonteCarloResult, folder: Path) -> dict[str, Any]:
    """Write samples.csv and the figures into ``folder``; return the summary entries."""
    write_samples_csv(result, folder / "samples.csv")
    histogram_figure(result).savefig(folder / "clearance_histogram.png", dpi=120)
    influence_figure(result).savefig(folder / "clearance_vs_parameters.png", dpi=120)
    files = ["samples.csv", "clearance_histogram.png", "clearance_vs_parameters.png"]
    files += write_rare_figures(result, folder)
    return {**monte_carlo_summary(result), "files": files}


def _classes_line(result: MonteCarloResult) -> str:
    """``failures by class: core 3, ...; pair contacts after both clear: 12 (not failures)``."""
    st = result.stats
    parts = [f"{k.replace('_', ' ')} {c.count}" for k, c in st.failures_by_class.items()
             if c.count or k in (CORE_CONTACT, PAIR_BEFORE_CLEAR, REQUIREMENT)]
    rule = "failures" if result.rules.pair_contact == "failure" else "not failures"
    return (f"failures by class: {', '.join(parts)}; samples with a pair contact after both "
            f"are clear: {st.pair_after_clear} ({rule})")


def console_monte_carlo(result: MonteCarloResult) -> list[str]:
    """The answer in a few lines."""
    st = result.stats
    lo, hi = st.p_collision_ci95
    where = {"threads": f"{result.workers} threads", "dask": f"{result.workers} Dask worker(s)"}
    lines = [f"{st.n} samples{_partial(result)}, {result.trajectories_per_s:.0f} "
             f"trajectories/s on {where.get(result.execution, '1 worker')}, "
             f"{result.backend} backend",
             f"p(contact or clearance < {result.requirement_m:g} m) = {st.p_collision:.3g}, "
             f"95 % CI [{lo:.3g}, {hi:.3g}], one-sided upper {st.p_collision_upper95:.3g}",
             _classes_line(result),
             "clearance quantiles: " + ", ".join(
                 f"{k} {v:.4f} m" for k, v in st.clearance_quantiles_m.items())]
    if result.compile_s is not None:
        lines.append(f"compiled the Monte Carlo kernels (one-off, cached): "
                     f"{result.compile_s:.0f} s")
    if result.accuracy is not None:
        a = result.accuracy
        lines.append(f"accuracy: clearance within {a.max_clearance_diff_m:.2g} m of the accurate "
                     f"re-run on {a.n} samples")
    lines.extend(console_lines(result.estimate, result.importance))
    if st.influence:
        name, rho = st.influence[0]
        lines.append(f"most influential: {name} (Spearman {rho:+.2f})")
    return lines
