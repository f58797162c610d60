"""Schema of a problem file: validated, immutable, SI units.

Every number is SI (m, kg, s, N, N m, Pa) except keys that end in ``_deg``
(degrees) or ``_deg_s`` (degrees per second); these are converted at the
edge, by the model builder. Unknown keys are rejected.
"""

from __future__ import annotations

from typing import Annotated, Literal

import numpy as np
from pydantic import Field, field_validator, model_validator

from sepcasadi import names
from sepcasadi.problem.aero import StrapOnAero
from sepcasadi.problem.design import Design
from sepcasadi.problem.dispersions import Dispersions
from sepcasadi.problem.strict import Strict

#: Problem names become folder names (``results/<name>/...``): one path component.
PROBLEM_NAME = r"^[A-Za-z0-9][A-Za-z0-9_.+-]{0,63}$"
MAX_N_OUTPUT = 20_000  # output times: (states + outputs) x n doubles; 5e-5 s on 1 s
MAX_CLEARANCE_STATIONS = 200  # model build: 41 -> 1 s, 500 -> 4 s, 1000 -> 11 s (3 pairs)
MAX_STRAPONS = 16
MAX_SPRINGS = 32  # per strap-on
MAX_TABLE = 10_000  # rows of a time table
MAX_UNCERTAIN = 1_000  # entries of uncertainty.parameters

Vec3 = tuple[float, float, float]
Mat3 = tuple[Vec3, Vec3, Vec3]
Positive = Annotated[float, Field(gt=0)]
NonNegative = Annotated[float, Field(ge=0)]


def _check_inertia(m: Mat3) -> Mat3:
    a = np.array(m, dtype=float)
    if not np.allclose(a, a.T, rtol=1e-9, atol=1e-9 * max(1.0, np.abs(a).max())):
        raise ValueError("inertia tensor is not symmetric")
    ev = np.linalg.eigvalsh(a)
    if ev.min() <= 0:
        raise ValueError(f"inertia tensor is not positive definite (eigenvalues {ev.tolist()})")
    tol = 1e-9 * ev.max()
    if ev[0] + ev[1] < ev[2] - tol:
        raise ValueError(
            "principal moments violate the triangle inequality "
            f"({ev[0]:.6g} + {ev[1]:.6g} < {ev[2]:.6g})"
        )
    return m


def _unit(v: Vec3, what: str) -> Vec3:
    n = float(np.linalg.norm(v))
    if abs(n - 1.0) > 1e-6:
        raise ValueError(f"{what} must be a unit vector (norm {n:.6g})")
    return v


class TimeTable(Strict):
    """A piecewise-linear factor of time, held at its end values outside."""

    time: tuple[float, ...] = Field(description="[s], strictly increasing",
                                    max_length=MAX_TABLE)
    factor: tuple[float, ...] = Field(description="[-], multiplies the loads",
                                      max_length=MAX_TABLE)

    @model_validator(mode="after")
    def _check(self) -> TimeTable:
        if len(self.time) != len(self.factor) or len(self.time) < 2:
            raise ValueError("time and factor need the same length, at least 2")
        if any(b <= a for a, b in zip(self.time, self.time[1:], strict=False)):
            raise ValueError("time must be strictly increasing")
        return self


class Surface(Strict):
    """Body outer surface for clearance: aft frustum, cylinder, nose cone.

    A solid of revolution about the body x axis; stations are measured from
    the CG [m]. From aft to fore: a flat aft face of radius ``aft_radius`` at
    ``x_aft``, a frustum of length ``aft_length`` to the cylinder's radius
    (a nozzle or boat-tail if narrower, a skirt if wider; for a nozzle
    protruding from a flat base give the nozzle exit as ``x_aft`` and the
    exit radius as ``aft_radius``: the frustum is then the envelope of the
    base corner and the nozzle rim), the cylinder, and a cone of length
    ``nose_length`` to the tip at ``x_nose``.
    """

    x_aft: float = Field(description="[m] aft end station (nozzle exit plane)")
    x_nose: float = Field(description="[m] nose tip station")
    radius: Positive = Field(description="[m] cylinder radius")
    nose_length: NonNegative = Field(0.0, description="[m] length of the nose cone")
    aft_length: NonNegative = Field(0.0, description="[m] length of the aft frustum")
    aft_radius: NonNegative | None = Field(
        None, description="[m] radius of the aft face (nozzle exit); default the cylinder's")

    @property
    def r_aft(self) -> float:
        """Radius of the aft face [m]."""
        return self.radius if self.aft_radius is None else self.aft_radius

    @model_validator(mode="after")
    def _check(self) -> Surface:
        if self.x_nose <= self.x_aft:
            raise ValueError("x_nose must lie forward of x_aft")
        if self.nose_length > self.x_nose - self.x_aft:
            raise ValueError("nose_length exceeds the body length")
        if self.nose_length + self.aft_length > self.x_nose - self.x_aft:
            raise ValueError("nose_length + aft_length exceed the body length")
        if self.aft_length == 0 and self.aft_radius is not None and self.aft_radius != self.radius:
            raise ValueError("aft_radius differs from radius but aft_length is 0")
        return self


class CoreThrust(Strict):
    """Core thrust: a constant body-frame force [N] and moment [N m] times a time table."""

    force_B: Vec3 = (0.0, 0.0, 0.0)
    moment_B: Vec3 = (0.0, 0.0, 0.0)
    table: TimeTable | None = None


class TailOff(Strict):
    """Strap-on tail-off loads in its separation plane, times a time table.

    ``side`` is positive away from the core, ``yawing_moment`` positive
    nose-opening (paper's sign convention, Table 2).
    """

    axial: float = Field(0.0, description="[N] along +x (forward)")
    side: float = Field(0.0, description="[N] + away from the core")
    yawing_moment: float = Field(0.0, description="[N m] + nose opening")
    table: TimeTable | None = None


class Spring(Strict):
    """A separation spring between a point on the core and one on a strap-on."""

    stiffness: NonNegative = Field(description="[N/m]")
    compression: Positive = Field(description="[m] initial compression = stroke")
    core_point_C: Vec3 = Field(description="[m] attachment on the core, core axes, from core CG")
    strapon_point_S: Vec3 = Field(description="[m] attachment on the strap-on, from its CG")
    direction_C: Vec3 | None = Field(
        None, description="unit line of action in core axes; default: the strap-on's outward"
    )
    pad_radius: Positive = Field(
        0.15, description="[m] the spring pushes only while its tip stays on a pad this size"
    )

    @field_validator("direction_C")
    @classmethod
    def _unit_direction(cls, v: Vec3 | None) -> Vec3 | None:
        return None if v is None else _unit(v, "direction_C")


class Body(Strict):
    """Mass properties, initial position and surface of one body."""

    mass: Positive = Field(description="[kg]")
    inertia_B: Mat3 = Field(description="[kg m^2] tensor about the CG, body axes")
    cg_L: Vec3 = Field(description="[m] d0: CG relative to the stack reference point at t=0")
    surface: Surface

    @field_validator("inertia_B")
    @classmethod
    def _inertia(cls, v: Mat3) -> Mat3:
        return _check_inertia(v)


class Core(Body):
    """The core vehicle."""

    thrust: CoreThrust = CoreThrust()


class StrapOn(Body):
    """One strap-on booster."""

    outward_C: Vec3 = Field(description="unit vector from core axis to strap-on, core axes")
    tail_off: TailOff = TailOff()
    springs: tuple[Spring, ...] = Field((), max_length=MAX_SPRINGS)
    aero: StrapOnAero | None = None

    @field_validator("outward_C")
    @classmethod
    def _outward(cls, v: Vec3) -> Vec3:
        _unit(v, "outward_C")
        if abs(v[0]) > 1e-9:
            raise ValueError("outward_C must be perpendicular to the core axis (x component 0)")
        return v


class Environment(Strict):
    """Flight condition at separation (Table 2)."""

    dynamic_pressure: NonNegative = Field(description="[Pa]")
    mach: NonNegative
    speed_of_sound: Positive = Field(description="[m/s]")
    angle_of_attack_deg: float = 0.0
    sideslip_deg: float = 0.0
    gravity_L: Vec3 = Field((0.0, 0.0, 0.0), description="[m/s^2] gravity in L")
    dynamic_pressure_model: Literal["own", "constant"] = Field(
        "own", description="own: each strap-on's q from its own airspeed, "
        "q_inf |u_S|^2 / V_inf^2 (density of the free stream); constant: q_inf and V_inf "
        "throughout (the flight condition of Table 2)")


class Forces(Strict):
    """Switches of each force model (off removes it from the equations)."""

    springs: bool = True
    thrust: bool = True
    aero: bool = True
    gravity: bool = True


class Simulation(Strict):
    """Integration settings."""

    t_final: Positive = Field(description="[s]")
    n_output: Annotated[int, Field(ge=2, le=MAX_N_OUTPUT)] = 201
    integrator: Literal["cvodes", "idas", "rk", "collocation", "dopri5"] = Field(
        "cvodes", description="cvodes, idas, rk, collocation (CasADi's plugins) or dopri5: "
        "simulate integrates with Dormand-Prince 5(4) in compiled C (scipy's RK45 step for "
        "step, about 3x faster than CVODES at the same accuracy); whatever needs derivatives "
        "(the evaluator, gradients, searches) runs CVODES Adams at the same tolerances, as "
        "does simulate without compiled code"
    )
    method: Literal["adams", "bdf"] = Field(
        "adams", description="CVODES multistep method: adams (functional iteration; the "
        "model is not stiff, fastest measured) or bdf (Newton)"
    )
    rtol: Positive = 1e-10
    atol: Positive = 1e-10
    contact_smoothing: Positive = Field(
        1e-4, description="[m] softplus width of the spring end-of-stroke"
    )
    clearance_stations: Annotated[int, Field(ge=2, le=MAX_CLEARANCE_STATIONS)] = 41
    quaternion_gain: NonNegative = Field(
        5.0, description="[1/s] rate at which the attitude quaternion's norm is pulled back "
        "to 1 (0: not at all); the exact motion does not depend on it. 5/s: a drift decays "
        "in 0.1 s (300 s of tumbling at rtol 1e-10: |q.q - 1| < 2e-10, against 5e-7 with "
        "0), and the paper problem takes as many CVODES steps as with 0 (10/s: 15 % more, "
        "the -2 gain eigenvalue meets the Adams stability limit)"
    )
    compiled: bool | Literal["auto"] = Field(
        "auto", description="run on generated, compiled C (cached) instead of CasADi's VM: "
        "true, false, or auto (compiled when a C compiler is found)"
    )


class PlumeKeepOut(Strict):
    """Keep-out cone of the core's plume: from its aft rim, opening aft."""

    half_angle_deg: Annotated[float, Field(gt=0, lt=90)] = Field(
        description="half-angle of the cone's flank from the core axis")
    length: Positive = Field(description="[m] extent aft of the core's aft face")


class Analysis(Strict):
    """What the hazard metric, the margins, the heuristic and the NLPs measure.

    The hazard metric (runtime/hazard.py) runs from the end of each strap-on's
    spring stroke until it is clear: its nose tip ``clear_distance`` aft of
    the core's aft face.
    """

    clear_distance: NonNegative = Field(
        0.0, description="[m] how far aft of the core's aft face the strap-on's nose "
        "must be for it to count as clear of the core")
    plume: PlumeKeepOut | None = Field(
        None, description="optional keep-out cone of the core's plume (reported, "
        "not a collision)")
    pair_contact: Literal["report", "failure"] = Field(
        "report", description="two strap-ons touching after both are clear of the core: "
        "report (reported with time and partner, not a failure) or failure; touching while "
        "either is not yet clear is always a failure")
    requirement_m: float = Field(
        0.0, description="[m] required hazard-metric clearance: with no failure contact, a "
        "smaller minimum gives the verdict below_requirement")
    window: tuple[float, float] | None = Field(
        None, description="[s] optional fixed window for gap build-up studies (the "
        "heuristic's); not the hazard metric. Collision checks always use the whole run."
    )

    @field_validator("window")
    @classmethod
    def _ordered(cls, v: tuple[float, float] | None) -> tuple[float, float] | None:
        if v is not None and not 0.0 <= v[0] <= v[1]:
            raise ValueError("window must satisfy 0 <= start <= end")
        return v


class UncertainParameter(Strict):
    """One more uncertain model parameter, by its name in the parameter table."""

    parameter: str = Field(description="model parameter name, e.g. strapons.windward.mass")
    low: float
    high: float

    @model_validator(mode="after")
    def _ordered(self) -> UncertainParameter:
        if not self.low <= self.high:
            raise ValueError("low must not exceed high")
        return self


class Uncertainty(Strict):
    """The uncertainty box of the worst-case search and the margins."""

    aero_fraction: NonNegative = Field(
        0.25, description="every aero multiplier of every strap-on in [1-f, 1+f]"
    )
    aero: bool = Field(True, description="include the aero multipliers at all")
    parameters: tuple[UncertainParameter, ...] = Field((), max_length=MAX_UNCERTAIN)


class Problem(Strict):
    """A whole separation problem."""

    name: str = Field(pattern=PROBLEM_NAME, description="letters, digits and _ . + -, starting "
                      "with a letter or digit, at most 64: it names the results folder")
    description: str = Field("", max_length=10_000)
    simulation: Simulation
    environment: Environment
    stack_rates_deg_s: Vec3 = Field((0.0, 0.0, 0.0), description="W0 [deg/s], body axes")
    forces: Forces = Forces()
    analysis: Analysis = Analysis()
    uncertainty: Uncertainty = Uncertainty()
    dispersions: Dispersions = Dispersions()
    design: Design | None = None
    core: Core
    strapons: dict[str, StrapOn] = Field(
        min_length=1, max_length=MAX_STRAPONS,
        description="by name: lower case, digits, inner underscores; not 'core'")

    @field_validator("strapons")
    @classmethod
    def _names(cls, v: dict[str, StrapOn]) -> dict[str, StrapOn]:
        for name in v:
            why = names.body_name_problem(name)
            if why is not None:
                raise ValueError(why)
        return v

    @model_validator(mode="after")
    def _window_inside(self) -> Problem:
        w = self.analysis.window
        if w is not None and w[1] > self.simulation.t_final:
            raise ValueError("analysis.window ends after simulation.t_final")
        return self

    @model_validator(mode="after")
    def _aero_present(self) -> Problem:
        if self.forces.aero:
            missing = [n for n, s in self.strapons.items() if s.aero is None]
            if missing:
                raise ValueError(
                    f"forces.aero is on but strapons.{missing[0]}.aero is missing"
                )
        return self
