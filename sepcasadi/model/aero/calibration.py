"""The paper's calibration of the interference, and its check against Table 1.

"Using these data [the 1.2 deg column of Table 1] and the free-body
aerodynamics for a 1.2-deg initial angle of incidence, the aerodynamic
interference field for this configuration has been generated for zero gap
using the Eqs. (9) and (10)": ``C_I(0) = C_test(1.2 deg) - C_F(beta(1.2 deg))``.
Every other Table 1 column is a check of the model (the paper's Fig. 5),
never calibration data, except under the inferred reading
(``two_column_fit``), whose slopes are fitted through it: its role is then
``fitted`` and no independent check is left.
"""

from __future__ import annotations

import math
from typing import Any

import casadi as ca

from sepcasadi.model.aero.equations import air_velocity_L, separation_sideslip
from sepcasadi.model.aero.forms import COEFFICIENTS, free_body_form
from sepcasadi.model.aero.free_body import free_body
from sepcasadi.problem.schema import Problem


def zero_gap_interference(test_value, free_body_value):
    """Interference at zero gap: the test value at the calibration incidence
    minus the free-body value there (Eqs. 9-10 solved for C_SI, C_YMI)."""
    return test_value - free_body_value


def sideslip_at_incidence(problem: Problem, strapon: str, incidence_deg: float) -> float:
    """Sideslip [rad] of a strap-on at zero gap when the vehicle flies at
    ``incidence_deg`` (and the problem's vehicle sideslip)."""
    env = problem.environment
    u = ca.DM(air_velocity_L(env.mach, env.speed_of_sound, math.radians(incidence_deg),
                             math.radians(env.sideslip_deg)))
    return float(separation_sideslip(u, ca.DM(problem.strapons[strapon].outward_C)))


def free_body_function(problem: Problem, strapon: str) -> ca.Function:
    """Numeric ``beta [rad] -> (C_SF, C_YMF)`` of a strap-on's nominal free-body data."""
    cfg = problem.strapons[strapon]
    form = free_body_form(cfg.aero, cfg.surface, problem.environment.mach,
                          make=lambda name, value, unit: value,
                          beta_of=lambda inc: sideslip_at_incidence(problem, strapon, inc))
    beta = ca.SX.sym("beta")
    fb = free_body(beta, form)
    return ca.Function("free_body", [beta], [fb.C_SF, fb.C_YMF], ["beta"], ["C_SF", "C_YMF"])


def table1_check(problem: Problem) -> list[dict[str, Any]]:
    """Model against every Table 1 test point at zero gap (the paper's Fig. 5).

    Rows: strap-on, coefficient, incidence, sideslip, free-body part,
    interference part, model (their sum, Eqs. 9-10, nominal multipliers
    ignored), test average, model - test, and the role of the column
    (``calibration``: reproduced by construction; ``check``: the test of the
    model). With ``two_column_fit`` both columns are fitted: no check is left.
    """
    rows = []
    for name, cfg in problem.strapons.items():
        if cfg.aero is None:
            continue
        aero = cfg.aero
        fb = free_body_function(problem, name)
        cal = aero.calibration_test
        b_cal = sideslip_at_incidence(problem, name, cal.incidence_deg)
        at_cal = dict(zip(COEFFICIENTS, (float(v) for v in fb(b_cal)), strict=True))
        interference = {c: zero_gap_interference(getattr(cal, c).average, at_cal[c])
                        for c in COEFFICIENTS}
        for tp in aero.tests:
            b = sideslip_at_incidence(problem, name, tp.incidence_deg)
            values = dict(zip(COEFFICIENTS, (float(v) for v in fb(b)), strict=True))
            role = ("calibration" if tp is cal else
                    "fitted" if aero.free_body.form == "two_column_fit" else "check")
            for c in COEFFICIENTS:
                model = values[c] + interference[c]
                test = getattr(tp, c).average
                rows.append({
                    "strapon": name, "coefficient": c, "incidence_deg": tp.incidence_deg,
                    "beta_deg": math.degrees(b), "free_body": values[c],
                    "interference": interference[c], "model": model, "test": test,
                    "difference": model - test, "role": role,
                })
    return rows
