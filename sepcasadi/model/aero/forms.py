"""Turn a strap-on's aero entry into its free-body form (symbols or numbers).

``make(name, value, unit)`` decides what a number becomes: a named model
parameter (``ParameterBuilder.scalar``) when the model is built, the value
itself when a table is computed. Names are relative to the strap-on's
``strapons.<name>.aero`` prefix.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from sepcasadi.model.aero.estimate import EstimateNumbers, estimate_numbers
from sepcasadi.model.aero.free_body import (
    Crossflow,
    EstimateForm,
    LinearForm,
    Reference,
    TableForm,
    make_spline,
)
from sepcasadi.problem.aero import (
    EstimateFreeBody,
    LinearFreeBody,
    StrapOnAero,
    TableFreeBody,
    TwoColumnFit,
)

Make = Callable[[str, float, str], object]
COEFFICIENTS = ("C_S", "C_YM")


def geometry_estimate(aero: StrapOnAero, surface, mach: float) -> EstimateNumbers:
    """The analytic estimate for this strap-on (its ``free_body.estimate`` entry).

    With another free-body form it still supplies the cross-flow term of the
    large-angle join and the default rate damping.
    """
    return estimate_numbers(aero.free_body.estimate, surface.x_nose, surface.x_aft,
                            surface.nose_length, surface.radius, aero.reference_area, mach)


def two_column_slopes(aero: StrapOnAero, beta_of: Callable[[float], float]) -> dict[str, float]:
    """The inferred reading's slopes: through the two Table 1 columns' averages."""
    p1, p2 = aero.tests
    b1, b2 = beta_of(p1.incidence_deg), beta_of(p2.incidence_deg)
    if abs(b2 - b1) < 1e-9:
        raise ValueError("the two test points give the same incidence in the strap-on's "
                         "separation plane")
    return {c: (getattr(p2, c).average - getattr(p1, c).average) / (b2 - b1)
            for c in COEFFICIENTS}


def two_column_range(aero: StrapOnAero, beta_of: Callable[[float], float]
                     ) -> tuple[float, float]:
    """Sideslip range [rad] of the two-column fit: its ``fitted_range_deg``, else
    the span of the two test sideslips."""
    fb = aero.free_body.two_column_fit
    if fb is not None and fb.fitted_range_deg is not None:
        lo, hi = (math.radians(v) for v in fb.fitted_range_deg)
        return lo, hi
    lo, hi = sorted(beta_of(tp.incidence_deg) for tp in aero.tests)
    return lo, hi


def free_body_form(aero: StrapOnAero, surface, mach: float, make: Make,
                   beta_of: Callable[[float], float]) -> LinearForm | TableForm | EstimateForm:
    """The free-body form of ``aero.free_body`` with its numbers made by ``make``.

    Parameters
    ----------
    aero, surface
        The strap-on's aero entry and surface (geometry of the estimate).
    mach
        Free-stream Mach number (fin estimate).
    make
        ``make(name, value, unit)``: a parameter symbol or the value.
    beta_of
        Strap-on sideslip [rad] at a vehicle incidence [deg] (two-column fit).
    """
    fb = getattr(aero.free_body, aero.free_body.form)
    est = geometry_estimate(aero, surface, mach)
    ref = Reference(make("moment_reference_x", aero.moment_reference_x, "m"),
                    make("reference_length", aero.reference_length, "m"))
    cf = Crossflow(make("free_body.crossflow_coefficient", est.crossflow_coefficient, "-"),
                   make("free_body.crossflow_cp_x", est.crossflow_cp_x, "m"))
    if isinstance(fb, EstimateFreeBody):
        return EstimateForm(
            nose_slope=make("free_body.nose_normal_slope", est.nose_normal_slope, "1/rad"),
            nose_x=make("free_body.nose_cp_x", est.nose_cp_x, "m"),
            fin_slope=make("free_body.fin_normal_slope", est.fin_normal_slope, "1/rad"),
            fin_x=make("free_body.fin_cp_x", est.fin_cp_x, "m"),
            crossflow=cf, ref=ref)
    if isinstance(fb, TableFreeBody):
        beta = np.radians(fb.beta_deg)
        return TableForm(
            f_S=make_spline("C_SF_table", beta, fb.C_S),
            f_YM=make_spline("C_YMF_table", beta, fb.C_YM),
            f_A=None if fb.C_A is None else make_spline("C_AF_table", beta, fb.C_A),
            lo=float(beta[0]), hi=float(beta[-1]), crossflow=cf, ref=ref)
    if isinstance(fb, LinearFreeBody):
        coef = {c: (getattr(fb, c).intercept, getattr(fb, c).slope) for c in COEFFICIENTS}
        lo, hi = (math.radians(v) for v in fb.fitted_range_deg)
    else:  # TwoColumnFit
        assert isinstance(fb, TwoColumnFit)
        slopes = two_column_slopes(aero, beta_of)
        coef = {c: (fb.intercept.get(c, 0.0), slopes[c]) for c in COEFFICIENTS}
        lo, hi = two_column_range(aero, beta_of)
    syms = {c: (make(f"free_body.{c}.intercept", a, "-"), make(f"free_body.{c}.slope", b, "1/rad"))
            for c, (a, b) in coef.items()}
    return LinearForm(a_S=syms["C_S"][0], b_S=syms["C_S"][1], a_YM=syms["C_YM"][0],
                      b_YM=syms["C_YM"][1], lo=lo, hi=hi, crossflow=cf, ref=ref)
