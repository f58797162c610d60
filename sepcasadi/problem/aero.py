"""Problem-file entries of a strap-on's aerodynamics (paper Eqs. 9-10, Table 1).

Coefficients are referred to ``reference_area``, ``reference_length`` and a
moment reference station ``moment_reference_x`` on the strap-on axis. The
free-body part (the strap-on alone) is one of four forms, chosen by
``free_body.form``:

- ``linear``: the paper's linear fits in sideslip (its Figs. 3-4), with the
  range they were fitted over;
- ``table``: C_S, C_YM (optionally C_A) against sideslip, a CasADi B-spline;
- ``estimate``: slender-body nose + viscous cross-flow (+ fins) from the
  strap-on's geometry (its ``surface``);
- ``two_column_fit``: the *inferred* reading of the unprinted Figs. 3-4: the
  linear free body of each strap-on whose slopes make the model reproduce
  both Table 1 columns (with an assumed intercept). It uses the second
  column, so that column is then no independent check of the model.

The interference at zero gap is always calibrated as the paper does: the
test at ``calibration_incidence_deg`` minus the free-body value there.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Annotated, Any, Literal

from pydantic import Field, model_validator

from sepcasadi.problem.strict import Strict

Positive = Annotated[float, Field(gt=0)]
NonNegative = Annotated[float, Field(ge=0)]


class CoefficientTest(Strict):
    """Zero-gap wind-tunnel values of one coefficient at one incidence (Table 1)."""

    top: tuple[float, ...]
    bottom: tuple[float, ...]

    @property
    def average(self) -> float:
        """Average of all printed values, as the paper's 'Average' row."""
        values = self.top + self.bottom
        return float(sum(values) / len(values))


class TestPoint(Strict):
    """Table 1 column pair of one strap-on at one vehicle incidence."""

    incidence_deg: float
    C_S: CoefficientTest
    C_YM: CoefficientTest


class Interference(Strict):
    """Decay of the interference coefficients with the opened lateral gap d."""

    law: Literal["exponential", "inverse_square"] = "exponential"
    decay_length: Positive = Field(description="[m] gap at which interference falls to 1/e (1/4)")


class Axial(Strict):
    """Axial-force coefficient against longitudinal gap (C_A of the paper)."""

    C_A_zero_gap: float = Field(description="[-] at zero longitudinal gap")
    C_A_free: float = Field(description="[-] far from the core")
    decay_length: Positive = Field(description="[m] longitudinal gap scale of the transition")


class Multipliers(Strict):
    """Uncertainty multipliers of each coefficient component (1 = nominal)."""

    C_SF: float = 1.0
    C_SI: float = 1.0
    C_YMF: float = 1.0
    C_YMI: float = 1.0
    C_A: float = 1.0


class LinearCoefficient(Strict):
    """``C(beta) = intercept + slope * beta`` (beta in rad)."""

    intercept: float = 0.0
    slope: float = Field(description="[1/rad]")


class LinearFreeBody(Strict):
    """The paper's free-body form: linear fits in sideslip (Figs. 3-4)."""

    C_S: LinearCoefficient
    C_YM: LinearCoefficient
    fitted_range_deg: tuple[float, float] = Field(
        description="[deg] sideslip range of the fit; beyond it the large-angle form joins")

    @model_validator(mode="after")
    def _range(self) -> LinearFreeBody:
        lo, hi = self.fitted_range_deg
        if not lo < hi:
            raise ValueError("fitted_range_deg must be (low, high) with low < high")
        return self


class TableFreeBody(Strict):
    """Free-body coefficients tabulated against sideslip (CasADi B-spline)."""

    beta_deg: tuple[float, ...] = Field(description="[deg] strictly increasing, >= 4 points")
    C_S: tuple[float, ...]
    C_YM: tuple[float, ...]
    C_A: tuple[float, ...] | None = Field(
        None, description="free-body axial coefficient; replaces axial.C_A_free if given")

    @model_validator(mode="after")
    def _shape(self) -> TableFreeBody:
        n = len(self.beta_deg)
        if n < 4:
            raise ValueError("a cubic B-spline table needs at least 4 sideslip points")
        if any(b <= a for a, b in zip(self.beta_deg, self.beta_deg[1:], strict=False)):
            raise ValueError("beta_deg must be strictly increasing")
        for key in ("C_S", "C_YM", "C_A"):
            col = getattr(self, key)
            if col is not None and len(col) != n:
                raise ValueError(f"{key} has {len(col)} values for {n} sideslip points")
        return self


class Fins(Strict):
    """Identical trapezoidal fins, equally spaced round the strap-on's base."""

    count: Annotated[int, Field(ge=2, le=8)] = 4
    root_chord: Positive = Field(description="[m]")
    tip_chord: NonNegative = Field(description="[m]")
    span: Positive = Field(description="[m] exposed span of one fin")
    x_root_leading_edge: float = Field(description="[m] station of the root leading edge")


class EstimateFreeBody(Strict):
    """Analytic estimate from the strap-on's ``surface``: nose + cross-flow (+ fins)."""

    nose_shape: Literal["cone", "tangent_ogive"] = "cone"
    crossflow_drag: Positive = Field(
        1.2, description="C_dc of the circular cylinder in cross-flow (subcritical)")
    crossflow_efficiency: Positive | None = Field(
        None, description="eta (finite-length factor); default from the fineness ratio")
    fins: Fins | None = None


class TwoColumnFit(Strict):
    """The inferred reading: free-body slopes through two Table 1 columns.

    With the interference calibrated on one column, slopes through both make
    the model reproduce both; the intercept cancels at zero gap (it only
    moves load between the free body and the gap-dependent interference).
    """

    intercept: dict[Literal["C_S", "C_YM"], float] = Field(
        description="the assumption it needs: C_SF(0) and C_YMF(0)")
    fitted_range_deg: tuple[float, float] | None = Field(
        None, description="[deg] sideslip range of the linear fit (the paper extrapolated "
        "its fits to 12 deg); None: the span of the two test sideslips. Beyond it the "
        "large-angle form joins")

    @model_validator(mode="after")
    def _range(self) -> TwoColumnFit:
        if self.fitted_range_deg is not None:
            lo, hi = self.fitted_range_deg
            if not lo < hi:
                raise ValueError("fitted_range_deg must be (low, high) with low < high")
        return self


class FreeBody(Strict):
    """Which free-body form the model uses, and the data of each form.

    Each form has its own sub-entry, so a derived problem file switches form
    by setting ``form`` and that sub-entry. The ``estimate`` entry is always
    there: it is also the large-angle (cross-flow) continuation of the linear
    fits and tables, and the default rate damping.
    """

    form: Literal["linear", "table", "estimate", "two_column_fit"]
    source: str = Field("", description="where the free-body data come from, and why")
    estimate: EstimateFreeBody = EstimateFreeBody()
    linear: LinearFreeBody | None = None
    table: TableFreeBody | None = None
    two_column_fit: TwoColumnFit | None = None

    @model_validator(mode="after")
    def _chosen_present(self) -> FreeBody:
        if getattr(self, self.form) is None:
            raise ValueError(f"form is {self.form!r} but the {self.form!r} entry is missing")
        return self

    @property
    def reading(self) -> str:
        """Name of the reading of the paper's unprinted Figs. 3-4 this form is."""
        if self.form == "estimate":
            fins = "with fins" if self.estimate.fins is not None else "finless"
            return f"estimate (geometric, {fins})"
        return READINGS[self.form]


READINGS = {
    "two_column_fit": "inferred (two-column)",
    "linear": "linear fits (given)",
    "table": "table (given)",
}


def aero_reading(forms: dict[str, FreeBody]) -> str:
    """One name for the readings of several strap-ons' free bodies (``a / b`` if mixed)."""
    names = sorted({fb.reading for fb in forms.values()})
    return " / ".join(names) if names else "none (no aerodynamics)"


def strapons_reading(strapons: Mapping[str, Any]) -> str:
    """:func:`aero_reading` of a problem's ``strapons`` (those without aero left out)."""
    return aero_reading({n: s.aero.free_body for n, s in strapons.items()
                         if s.aero is not None})


class Damping(Strict):
    """Rate damping of the strap-on's transverse rotation."""

    C_mq: float | None = Field(
        None, description="[1/rad] on omega*l/(2V); None: the slender-body estimate")


class StrapOnAero(Strict):
    """The paper's free-body + interference model for one strap-on (Eqs. 9-10)."""

    reference_area: Positive = Field(description="[m^2]")
    reference_length: Positive = Field(description="[m]")
    moment_reference_x: float = Field(
        0.0, description="[m] station (from the CG, +forward) the moment coefficients refer to")
    free_body: FreeBody
    tests: tuple[TestPoint, ...] = Field(min_length=1, description="Table 1 columns")
    calibration_incidence_deg: float = Field(
        description="incidence of the test whose residual defines the interference (1.2 deg)"
    )
    beta_max_deg: Positive = Field(
        30.0, description="[deg] |beta| beyond which no model here is valid (warning)")
    interference: Interference
    axial: Axial
    damping: Damping = Damping()
    multipliers: Multipliers = Multipliers()

    @model_validator(mode="after")
    def _calibration_point(self) -> StrapOnAero:
        if not any(abs(tp.incidence_deg - self.calibration_incidence_deg) < 1e-12
                   for tp in self.tests):
            raise ValueError("no test point at calibration_incidence_deg")
        if self.free_body.form == "two_column_fit" and len(self.tests) != 2:
            raise ValueError("free_body.form two_column_fit needs exactly two test points")
        return self

    @property
    def calibration_test(self) -> TestPoint:
        """The Table 1 column the interference is calibrated on."""
        return min(self.tests, key=lambda tp: abs(tp.incidence_deg -
                                                  self.calibration_incidence_deg))
