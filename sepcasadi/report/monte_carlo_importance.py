"""summary.json blocks and console lines of the rare-failure estimate: FORM per mode,
importance sampling, and the one ``p_failure``."""

from __future__ import annotations

import math
from typing import Any

from sepcasadi.studies.monte_carlo_estimate import FailureEstimate
from sepcasadi.studies.monte_carlo_form import FormMode, FormStudy
from sepcasadi.studies.monte_carlo_importance import ImportanceResult
from sepcasadi.studies.monte_carlo_subset import SubsetEstimate


def _num(x: float | None) -> float | None:
    return None if x is None or not math.isfinite(x) else float(x)


def form_mode_summary(m: FormMode, study: FormStudy) -> dict[str, Any]:
    """One mode: beta, Phi(-beta), the design point (u and physical), active part and time."""
    u = None if m.u is None else {lab: float(x) for lab, x, r in zip(
        study.entry_labels, m.u, study.random_entries, strict=True) if r}
    return {
        "mode": m.mode.name, "kind": m.mode.kind, "strapons": list(m.mode.strapons),
        "beta": _num(m.beta), "beta_nlp": _num(m.beta_nlp), "p_form": _num(m.p_form),
        "verified": m.verified, "g_exact_m": _num(m.g_exact_m),
        "unreachable": m.unreachable, "g_closest_m": _num(m.g_closest_m),
        "parts": None if m.parts is None else list(m.parts), "t_s": _num(m.t_s),
        "design_point_u": u, "design_point": m.values, "message": m.message,
        "windows": [{"t_range_s": list(w.t_range), "beta_linear": _num(w.beta_linear),
                     "converged": s.converged, "beta": _num(s.beta),
                     "unreachable": s.unreachable, "g_closest_m": _num(s.g_closest),
                     "starts": [{"label": r.label, "status": r.status,
                                 "beta": _num(r.beta), "g_m": _num(r.g),
                                 "iterations": r.iterations} for r in s.runs]}
                    for w, s in m.windows],
    }


def importance_summary(imp: ImportanceResult | None) -> dict[str, Any] | None:
    """The ``importance_sampling`` block (None: not run)."""
    if imp is None:
        return None
    e = imp.estimate
    return {
        "n": e.n, "proposal_failures": e.failures, "p": _num(e.p), "log10_p": _num(e.log10_p),
        "se": _num(e.se), "ci95": None if e.ci95 is None else list(e.ci95),
        "effective_n": _num(e.ess), "effective_failures": _num(e.ess_failures),
        "reliable": e.reliable, "reason": e.reason,
        "failure_mode_shares": dict(e.mode_shares), "failure_mode_counts": dict(e.mode_counts),
        "failure_class_counts": dict(imp.failure_class_counts),
        "proposal": {"centres": list(imp.mixture.labels),
                     "shares": [float(a) for a in imp.mixture.shares],
                     "defensive_share": imp.mixture.defensive},
        "form": [form_mode_summary(m, imp.form) for m in imp.form.modes],
        "method": "FORM design point per failure mode by IPOPT (exact AD gradients, "
                  "multistart), verified on the exact hazard metric; a mixture of unit "
                  "normals shifted to the design points plus a defensive share of the "
                  "nominal density; log-space weights, normal-approximation 95 % interval, "
                  "Kish effective sample sizes",
    }


def subset_summary(sub: SubsetEstimate | None) -> dict[str, Any] | None:
    """The ``subset_simulation`` block (None: not run)."""
    if sub is None:
        return None
    return {"p": _num(sub.p), "cov": _num(sub.cov),
            "ci95": None if sub.ci95 is None else list(sub.ci95), "reached": sub.reached,
            "thresholds_m": list(sub.thresholds), "n_per_level": sub.n_per_level,
            "evaluations": sub.evaluations, "acceptance": list(sub.acceptance),
            "reason": sub.reason,
            "method": "subset simulation (Au & Beck 2001), p0 = 0.1, modified Metropolis; "
                      "lognormal 95 % interval from the coefficient of variation"}


def estimate_summary(est: FailureEstimate) -> dict[str, Any]:
    """The ``p_failure`` block."""
    return {"p": _num(est.p), "ci95": None if est.ci95 is None else list(est.ci95),
            "method": est.method, "reliable": est.reliable, "reason": est.reason,
            "effective_failures": _num(est.effective_failures)}


def console_lines(est: FailureEstimate, imp: ImportanceResult | None) -> list[str]:
    """The estimate in a few lines: which method, the interval, the ESS, the modes."""
    ci = ("no honest interval" if est.ci95 is None else
          f"95 % CI [{est.ci95[0]:.3g}, {est.ci95[1]:.3g}]")
    flag = "" if est.reliable else " (NOT reliable)"
    ess = ("" if not math.isfinite(est.effective_failures) else
           f"; effective failures {est.effective_failures:.1f}")
    how = "subset simulation" if est.method == "subset" else f"{est.method} sampling"
    lines = [f"p_failure = {est.p:.3g}, {ci}, by {how}{flag}{ess}"]
    if imp is not None:
        e = imp.estimate
        lines.append(f"importance sampling: {e.failures} of {e.n} proposal samples fail, "
                     f"ESS {e.ess:.0f} overall, {e.ess_failures:.1f} among failures; "
                     f"{e.reason}")
        for m in imp.form.modes:
            if m.beta is not None:
                where = f"{'/'.join(m.parts or ())} at {m.t_s:.3f} s" if m.t_s is not None else ""
                lines.append(f"  {m.mode.name}: beta {m.beta:.2f}, Phi(-beta) {m.p_form:.2g}, "
                             f"{where}; share of failures "
                             f"{e.mode_shares.get(m.mode.name, 0.0):.2f}")
            else:
                lines.append(f"  {m.mode.name}: {m.message}")
    return lines
