"""Numbers behind the equivalents of the paper's Figs. 3-5 (no plotting here)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sepcasadi.model.aero.calibration import (
    free_body_function,
    sideslip_at_incidence,
    table1_check,
    zero_gap_interference,
)
from sepcasadi.model.aero.forms import two_column_range
from sepcasadi.problem.schema import Problem


@dataclass(frozen=True)
class StrapOnCurves:
    """One strap-on: free body against sideslip; zero-gap model against incidence."""

    beta_deg: np.ndarray
    C_SF: np.ndarray
    C_YMF: np.ndarray
    data_range_deg: tuple[float, float] | None  # fitted range / table span (None: estimate)
    incidence_deg: np.ndarray
    model: dict[str, np.ndarray]  # "C_S", "C_YM" -> zero-gap total at each incidence
    free_body: dict[str, np.ndarray]
    interference: dict[str, float]
    tests: tuple[tuple[float, str, float, float, tuple[float, ...]], ...]
    # (incidence, role, C_S average, C_YM average, individual values of C_S then C_YM)


@dataclass(frozen=True)
class AeroCurves:
    """Per strap-on curves and the Table 1 check rows."""

    strapons: dict[str, StrapOnCurves]
    rows: tuple[dict, ...]
    form: str


def _data_range(problem: Problem, name: str) -> tuple[float, float] | None:
    fb = problem.strapons[name].aero.free_body
    if fb.form == "linear":
        return fb.linear.fitted_range_deg
    if fb.form == "table":
        return fb.table.beta_deg[0], fb.table.beta_deg[-1]
    if fb.form == "two_column_fit":
        lo, hi = two_column_range(problem.strapons[name].aero,
                                  lambda inc: sideslip_at_incidence(problem, name, inc))
        return math.degrees(lo), math.degrees(hi)
    return None


def aero_curves(problem: Problem, beta_max_deg: float = 20.0,
                incidence_deg: tuple[float, float] = (0.0, 5.0)) -> AeroCurves:
    """Free-body coefficients against sideslip (Figs. 3-4) and the zero-gap model
    against vehicle incidence with the Table 1 points (Fig. 5), per strap-on."""
    rows = tuple(table1_check(problem))
    out = {}
    beta = np.linspace(-beta_max_deg, beta_max_deg, 161)
    alpha = np.linspace(*incidence_deg, 51)
    for name, cfg in problem.strapons.items():
        if cfg.aero is None:
            continue
        fb = free_body_function(problem, name)
        cs, cym = (np.array([float(fb(math.radians(b))[k]) for b in beta]) for k in range(2))
        b_alpha = [sideslip_at_incidence(problem, name, a) for a in alpha]
        free = {c: np.array([float(fb(b)[k]) for b in b_alpha])
                for k, c in enumerate(("C_S", "C_YM"))}
        cal = cfg.aero.calibration_test
        b_cal = sideslip_at_incidence(problem, name, cal.incidence_deg)
        inter = {c: zero_gap_interference(getattr(cal, c).average, float(fb(b_cal)[k]))
                 for k, c in enumerate(("C_S", "C_YM"))}
        role = {r["incidence_deg"]: r["role"] for r in rows if r["strapon"] == name}
        tests = tuple((tp.incidence_deg, role[tp.incidence_deg], tp.C_S.average,
                       tp.C_YM.average, tp.C_S.top + tp.C_S.bottom + tp.C_YM.top + tp.C_YM.bottom)
                      for tp in cfg.aero.tests)
        out[name] = StrapOnCurves(beta, cs, cym, _data_range(problem, name), alpha,
                                  {c: free[c] + inter[c] for c in free}, free, inter, tests)
    forms = sorted({problem.strapons[n].aero.free_body.form for n in out})
    return AeroCurves(out, rows, "/".join(forms))
