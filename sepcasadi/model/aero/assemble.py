"""Symbolic aerodynamics of each strap-on for the model builder.

Parameter names are ``strapons.<name>.aero.<entry>`` (what ``--set`` and the
uncertainty box take); outputs ``<name>.<quantity>`` (``sepcasadi.names``):
``beta``, ``q`` (its dynamic pressure), ``C_S``, ``C_YM``, ``C_A`` and their
parts ``C_SF``, ``C_SI``, ``C_YMF``, ``C_YMI``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca

from sepcasadi import names
from sepcasadi.errors import ProblemError
from sepcasadi.model.aero.calibration import sideslip_at_incidence, zero_gap_interference
from sepcasadi.model.aero.equations import (
    air_velocity_L,
    axial_coefficient,
    interference_decay,
    own_dynamic_pressure,
    separation_sideslip,
    side_force_eq9,
    yawing_moment_eq10,
)
from sepcasadi.model.aero.forms import COEFFICIENTS, free_body_form, geometry_estimate
from sepcasadi.model.aero.free_body import free_body
from sepcasadi.model.aero.loads import LoadInputs, aero_force_moment
from sepcasadi.problem.schema import Problem

MULTIPLIERS = ("C_SF", "C_SI", "C_YMF", "C_YMI", "C_A")


@dataclass(frozen=True)
class AeroEnvironment:
    """Free stream of the run: air velocity in L, its speed, its dynamic pressure."""

    v_air_L: ca.SX
    speed: ca.SX
    q: ca.SX


@dataclass(frozen=True)
class StrapOnAeroLoads:
    """Force and moment about the CG (strap-on axes) and the named outputs."""

    force_S: ca.SX
    moment_S: ca.SX
    outputs: tuple[tuple[str, ca.SX, str], ...]


def aero_environment(pb, problem: Problem) -> AeroEnvironment:
    """Table 2's free stream as parameters ``environment.*``."""
    env = problem.environment
    q = pb.scalar("environment.dynamic_pressure", env.dynamic_pressure, "Pa")
    mach = pb.scalar("environment.mach", env.mach, "-")
    a_snd = pb.scalar("environment.speed_of_sound", env.speed_of_sound, "m/s")
    alpha = pb.scalar("environment.angle_of_attack", math.radians(env.angle_of_attack_deg), "rad")
    beta_v = pb.scalar("environment.sideslip", math.radians(env.sideslip_deg), "rad")
    return AeroEnvironment(ca.vertcat(*air_velocity_L(mach, a_snd, alpha, beta_v)),
                           mach * a_snd, q)


def _load_inputs(problem: Problem, name: str, env: AeroEnvironment, u_S: ca.SX, form,
                 make) -> LoadInputs:
    """Strap-on ``name``'s dynamic pressure and speed, reference sizes and damping.

    ``environment.dynamic_pressure_model``: ``own`` (default) scales q with the
    strap-on's own airspeed squared, the damping with its own speed;
    ``constant`` keeps the free stream's q and speed.
    """
    cfg = problem.strapons[name]
    a = cfg.aero
    speed_sq = ca.dot(u_S, u_S)
    c_mq = a.damping.C_mq
    if c_mq is None:  # the same isolated-body estimate as the free-body slopes
        c_mq = geometry_estimate(a, cfg.surface, problem.environment.mach).damping_C_mq(
            a.reference_length)
    if problem.environment.dynamic_pressure_model == "constant":
        q, speed = env.q, env.speed  # Table 2's flight condition throughout
    else:
        q, speed = own_dynamic_pressure(env.q, speed_sq, env.speed), ca.sqrt(speed_sq)
    return LoadInputs(q=q, speed=speed,
                      reference_area=make("reference_area", a.reference_area, "m^2"),
                      reference_length=form.ref.length, moment_reference_x=form.ref.x,
                      C_mq=make("damping.C_mq", c_mq, "1/rad"))


def strapon_aero(pb, problem: Problem, name: str, env: AeroEnvironment, u_S: ca.SX,
                 omega_S: ca.SX, outward_S: ca.SX, d: ca.SX, dx: ca.SX) -> StrapOnAeroLoads:
    """Loads of strap-on ``name`` (Eqs. 9-10 with the paper's calibration).

    Parameters
    ----------
    u_S, omega_S
        Its velocity relative to the air and its rates, its own axes.
    outward_S
        Its outward direction in its axes (the t = 0 one).
    d, dx
        Lateral gap opened since t = 0, and aft fall along the core axis [m].

    Raises
    ------
    ProblemError
        The free-body data cannot be formed (two test columns at one sideslip,
        fins at subsonic speed); the message names the key path.
    """
    cfg = problem.strapons[name]
    a = cfg.aero
    pre = f"strapons.{name}.aero"

    def make(entry: str, value: float, unit: str) -> ca.SX:
        return pb.scalar(f"{pre}.{entry}", value, unit)

    try:
        form = free_body_form(a, cfg.surface, problem.environment.mach, make,
                              beta_of=lambda inc: sideslip_at_incidence(problem, name, inc))
    except ValueError as exc:
        raise ProblemError(f"{pre}.free_body: {exc}") from None
    k = {m: make(f"multipliers.{m}", getattr(a.multipliers, m), "-") for m in MULTIPLIERS}
    beta = separation_sideslip(u_S, outward_S)
    fb = free_body(beta, form)
    fb_cal = free_body(sideslip_at_incidence(problem, name, a.calibration_incidence_deg), form)
    cal = a.calibration_test
    i0 = {c: zero_gap_interference(make(f"{c}.calibration_test", getattr(cal, c).average, "-"),
                                   v) for c, v in zip(COEFFICIENTS, (fb_cal.C_SF, fb_cal.C_YMF),
                                                      strict=True)}
    decay = interference_decay(d, make("interference.decay_length",
                                       a.interference.decay_length, "m"), a.interference.law)
    parts = {"C_SF": k["C_SF"] * fb.C_SF, "C_SI": k["C_SI"] * i0["C_S"] * decay,
             "C_YMF": k["C_YMF"] * fb.C_YMF, "C_YMI": k["C_YMI"] * i0["C_YM"] * decay}
    c_s = side_force_eq9(parts["C_SF"], parts["C_SI"])
    c_ym = yawing_moment_eq10(parts["C_YMF"], parts["C_YMI"])
    ax = a.axial
    c_a_free = make("axial.C_A_free", ax.C_A_free, "-") if fb.C_A is None else fb.C_A
    c_a = k["C_A"] * axial_coefficient(dx, make("axial.C_A_zero_gap", ax.C_A_zero_gap, "-"),
                                       c_a_free, make("axial.decay_length", ax.decay_length, "m"))
    li = _load_inputs(problem, name, env, u_S, form, make)
    force, moment = aero_force_moment(c_s, c_ym, c_a, outward_S, omega_S, li)
    outs = [(names.output(name, "beta"), beta, "rad"), (names.output(name, "q"), li.q, "Pa"),
            (names.output(name, "C_S"), c_s, "-"), (names.output(name, "C_YM"), c_ym, "-"),
            (names.output(name, "C_A"), c_a, "-")]
    outs += [(names.output(name, key), expr, "-") for key, expr in parts.items()]
    return StrapOnAeroLoads(force, moment, tuple(outs))
