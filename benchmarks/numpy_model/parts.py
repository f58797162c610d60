"""The bodies, springs and aerodynamics of the baseline model (numbers read from ``p``)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class RigidBody:
    """Mass properties and initial CG position of one body."""

    mass: float
    inertia_B: np.ndarray
    inertia_inv_B: np.ndarray
    cg_L0: np.ndarray


@dataclass(frozen=True)
class SpringsNp:
    """The separation springs of one strap-on, one row per spring.

    Points are from each body's CG in its own axes [m]; ``direction_C`` is
    the line of action, fixed in the core; ``extension_offset`` is
    ``(P_S0 - P_C0) . n_C`` at t = 0 [m].
    """

    stiffness: np.ndarray  # (n,) [N/m]
    compression: np.ndarray  # (n,) [m]
    core_point_C: np.ndarray  # (n, 3)
    strapon_point_S: np.ndarray  # (n, 3)
    direction_C: np.ndarray  # (n, 3)
    extension_offset: np.ndarray  # (n,)
    strapon_arm_S: np.ndarray  # (3, 3n) [skew(s_1) .. skew(s_n)]: sum_j s_j x F_j = arm @ F.ravel()
    pad_radius: np.ndarray  # (n,) [m] the tip pushes only while its sideways slip is below it
    slip0_C: np.ndarray  # (n, 3) part of P_S0 - P_C0 perpendicular to n_C [m]


@dataclass(frozen=True)
class AeroNp:
    """The paper's aerodynamic model of one strap-on, numbers from ``p``."""

    q_inf: float
    speed_inf: float
    area: float
    reference_length: float
    x_ref: float
    form: str  # "estimate" or "linear"
    fb: dict[str, float]  # the form's numbers (see _free_body)
    edges: tuple[float, float]  # fitted range of a linear form [rad]
    tests: dict[str, float]  # calibration-test averages
    beta_cal: float
    decay_length: float
    law: str
    C_A_zero_gap: float
    C_A_free: float
    axial_decay_length: float
    C_mq: float
    k: dict[str, float]
    constant_q: bool = False  # environment.dynamic_pressure_model: constant


def _free_body(ae: AeroNp, beta: float) -> tuple[float, float]:
    """C_SF, C_YMF at ``beta`` [rad] (estimate, or linear with the large-angle join)."""
    fb, lref, xr = ae.fb, ae.reference_length, ae.x_ref

    def crossflow(b: float) -> np.ndarray:
        n = fb["crossflow_coefficient"] * math.sin(b) * abs(math.sin(b))
        return np.array([-n, -n * (fb["crossflow_cp_x"] - xr) / lref])

    if ae.form == "estimate":
        sc = math.sin(beta) * math.cos(beta)
        n_nose, n_fin = fb["nose_normal_slope"] * sc, fb["fin_normal_slope"] * sc
        c = crossflow(beta)
        return (-(n_nose + n_fin) + c[0],
                -(n_nose * (fb["nose_cp_x"] - xr) + n_fin * (fb["fin_cp_x"] - xr)) / lref + c[1])
    a = np.array([fb["C_S.intercept"], fb["C_YM.intercept"]])
    b = np.array([fb["C_S.slope"], fb["C_YM.slope"]])
    lo, hi = ae.edges
    if lo <= beta <= hi:
        out = a + b * beta
    else:
        e = hi if beta > hi else lo
        # d/db of sin(b) |sin(b)| is 2 |sin(b)| cos(b) (a central difference here
        # carried ~1e-9 of rounding into the join at 12 deg)
        dn = fb["crossflow_coefficient"] * 2.0 * abs(math.sin(e)) * math.cos(e)
        tangent = np.array([-dn, -dn * (fb["crossflow_cp_x"] - xr) / lref])
        out = (a + b * e + b * (math.sin(2 * beta) - math.sin(2 * e)) / (2 * math.cos(2 * e))
               + crossflow(beta) - crossflow(e) - tangent * (beta - e))
    return float(out[0]), float(out[1])


@dataclass(frozen=True)
class StrapOnNp:
    """A strap-on: rigid body, outward direction, tail-off, springs, aero."""

    name: str
    body: RigidBody
    outward: np.ndarray
    tail_force_S: np.ndarray
    tail_moment_S: np.ndarray
    tail_table: tuple[np.ndarray, np.ndarray] | None
    springs: SpringsNp | None
    aero: AeroNp | None
