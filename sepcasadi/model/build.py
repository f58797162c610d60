"""Assemble the symbolic model of one core and N strap-ons from a Problem."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import casadi as ca

from sepcasadi import names as nm
from sepcasadi.model.aero import assemble as aero_assemble
from sepcasadi.model.clearance import SurfaceParams
from sepcasadi.model.frames import euler321_from_dcm
from sepcasadi.model.geometry_outputs import add_geometry_outputs, lateral_gaps, surface_params
from sepcasadi.model.model import Model, VariableTable, VerdictRules, state_table
from sepcasadi.model.parameters import ParameterBuilder
from sepcasadi.model.rigid_body import (
    N_STATE,
    BodyState,
    initial_state,
    rigid_body_derivative,
)
from sepcasadi.model.springs import SpringParams, spring_loads
from sepcasadi.model.thrust import separation_plane_loads, time_factor
from sepcasadi.problem.schema import Body, Problem, TimeTable


@dataclass
class _BodyParts:
    """Per-body symbols collected during assembly (internal)."""

    name: str
    mass: ca.SX
    inertia: ca.SX
    cg_L0: ca.SX
    surface: SurfaceParams
    state: BodyState
    force: list = field(default_factory=list)
    moment: list = field(default_factory=list)


class _Outputs:
    """Ordered named outputs (internal)."""

    def __init__(self) -> None:
        self.names: list[str] = []
        self.units: list[str] = []
        self.exprs: list[ca.SX] = []

    def add(self, name: str, expr: ca.SX, unit: str) -> None:
        self.names.append(name)
        self.units.append(unit)
        self.exprs.append(expr)


def build_model(problem: Problem) -> Model:
    """Build the CasADi Functions of a problem (no numerics happen here).

    Raises
    ------
    ProblemError
        A strap-on's Table 1 data do not fix its fits (the message names the
        key path; the command line adds the file).
    ValueError
        Two states, outputs or parameters would share a name (a bug: body
        names are validated when the problem is loaded).
    """
    pb = ParameterBuilder()
    names = (nm.CORE, *problem.strapons)
    x = ca.SX.sym("x", N_STATE * len(names))
    t = ca.SX.sym("t")
    states = [BodyState.from_vector(x[N_STATE * i : N_STATE * (i + 1)]) for i in range(len(names))]
    bodies_cfg: list[Body] = [problem.core, *problem.strapons.values()]
    prefixes = ["core"] + [f"strapons.{n}" for n in problem.strapons]
    parts = [_body_parts(pb, pre, cfg, st, n)
             for pre, cfg, st, n in zip(prefixes, bodies_cfg, states, names, strict=True)]
    core, straps = parts[0], parts[1:]
    gain = pb.scalar("simulation.quaternion_gain", problem.simulation.quaternion_gain, "1/s")
    w0 = pb.vector("stack_rates", [math.radians(v) for v in problem.stack_rates_deg_s], "rad/s")
    outs = _Outputs()
    outward = {
        s.name: pb.vector(f"strapons.{s.name}.outward_C", cfg.outward_C, "-")
        for s, cfg in zip(straps, problem.strapons.values(), strict=True)
    }

    stroke_left = _add_loads(pb, t, problem, parts, outward, outs)

    xdot = ca.vertcat(*[
        rigid_body_derivative(b.state, b.mass, b.inertia, _sum3(b.force), _sum3(b.moment),
                              gain)
        for b in parts
    ])
    add_geometry_outputs(pb, problem, core, straps, outward, outs.add, stroke_left)
    _add_attitude_outputs(parts, outs)
    _add_conservation_outputs(parts, outs)

    p, table = pb.build()
    states_tab = state_table(names)
    nm.check_unique(states_tab.names, "states")
    nm.check_unique(outs.names, "outputs")
    nm.check_unique(table.names, "parameters")
    x0 = ca.vertcat(*[initial_state(b.cg_L0, w0) for b in parts])
    return Model(
        f=ca.Function("f", [t, x, p], [xdot], ["t", "x", "p"], ["xdot"]),
        outputs=ca.Function("outputs", [t, x, p], [ca.vertcat(*outs.exprs)],
                            ["t", "x", "p"], ["y"]),
        x0=ca.Function("x0", [p], [x0], ["p"], ["x0"]),
        states=states_tab,
        output_table=VariableTable(tuple(outs.names), tuple(outs.units)),
        params=table,
        core_name=nm.CORE,
        strapon_names=tuple(problem.strapons),
        rules=verdict_rules(problem),
    )


def verdict_rules(problem: Problem) -> VerdictRules:
    """What the verdict counts, from the problem's ``analysis`` and aero validity limits."""
    ana = problem.analysis
    return VerdictRules(
        pair_contact=ana.pair_contact, requirement_m=float(ana.requirement_m),
        beta_max=tuple((n, math.radians(s.aero.beta_max_deg))
                       for n, s in problem.strapons.items() if s.aero is not None))


def _add_loads(pb: ParameterBuilder, t: ca.SX, problem: Problem, parts: list[_BodyParts],
               outward: dict, outs: _Outputs) -> dict[str, list]:
    """Every force model the problem switches on; the springs' stroke margins."""
    core, straps = parts[0], parts[1:]
    if problem.forces.gravity:
        g_L = pb.vector("environment.gravity_L", problem.environment.gravity_L, "m/s^2")
        for b in parts:
            b.force.append(b.state.C_BL @ (b.mass * g_L))
    if problem.forces.thrust:
        _add_thrust(pb, t, problem, core, straps, outward)
    stroke_left: dict[str, list] = {}
    if problem.forces.springs:
        stroke_left = _add_springs(pb, problem, core, straps, outward, outs)
    if problem.forces.aero:
        _add_aero(pb, problem, core, straps, outward, outs)
    return stroke_left


def _sum3(terms: list) -> ca.SX:
    total = ca.SX.zeros(3)
    for term in terms:
        total = total + term
    return total


def _body_parts(pb: ParameterBuilder, pre: str, cfg: Body, st: BodyState, name: str) -> _BodyParts:
    s = cfg.surface
    return _BodyParts(
        name=name,
        mass=pb.scalar(f"{pre}.mass", cfg.mass, "kg"),
        inertia=pb.symmetric(f"{pre}.inertia_B", cfg.inertia_B, "kg m^2"),
        cg_L0=pb.vector(f"{pre}.cg_L", cfg.cg_L, "m"),
        surface=surface_params(pb, pre, s),
        state=st,
    )


def _table(pb: ParameterBuilder, pre: str, table: TimeTable | None) -> tuple:
    if table is None:
        return None, None
    return pb.vector(f"{pre}.table.time", table.time, "s"), pb.vector(
        f"{pre}.table.factor", table.factor, "-")


def _add_thrust(pb, t, problem: Problem, core: _BodyParts, straps, outward) -> None:
    thr = problem.core.thrust
    factor = time_factor(t, *_table(pb, "core.thrust", thr.table))
    core.force.append(factor * pb.vector("core.thrust.force_B", thr.force_B, "N"))
    core.moment.append(factor * pb.vector("core.thrust.moment_B", thr.moment_B, "N m"))
    for s in straps:
        cfg = problem.strapons[s.name].tail_off
        pre = f"strapons.{s.name}.tail_off"
        factor = time_factor(t, *_table(pb, pre, cfg.table))
        force, moment = separation_plane_loads(
            pb.scalar(f"{pre}.axial", cfg.axial, "N"),
            pb.scalar(f"{pre}.side", cfg.side, "N"),
            pb.scalar(f"{pre}.yawing_moment", cfg.yawing_moment, "N m"),
            outward[s.name],
        )
        s.force.append(factor * force)
        s.moment.append(factor * moment)


def _add_springs(pb, problem: Problem, core: _BodyParts, straps, outward,
                 outs) -> dict[str, list]:
    """Add the springs' loads; return each strap-on's springs' stroke left [m]."""
    stroke_left: dict[str, list] = {}
    width = pb.scalar("simulation.contact_smoothing", problem.simulation.contact_smoothing, "m")
    for s in straps:
        total = 0
        stroke_left[s.name] = []
        for j, sp in enumerate(problem.strapons[s.name].springs):
            pre = f"strapons.{s.name}.springs.{j}"
            direction = (outward[s.name] if sp.direction_C is None
                         else pb.vector(f"{pre}.direction_C", sp.direction_C, "-"))
            compression = pb.scalar(f"{pre}.compression", sp.compression, "m")
            loads = spring_loads(core.state, s.state, SpringParams(
                stiffness=pb.scalar(f"{pre}.stiffness", sp.stiffness, "N/m"),
                compression=compression,
                core_point_C=pb.vector(f"{pre}.core_point_C", sp.core_point_C, "m"),
                strapon_point_S=pb.vector(f"{pre}.strapon_point_S", sp.strapon_point_S, "m"),
                direction_C=direction,
                core_cg_L0=core.cg_L0,
                strapon_cg_L0=s.cg_L0,
                pad_radius=pb.scalar(f"{pre}.pad_radius", sp.pad_radius, "m"),
            ), width)
            core.force.append(loads.force_C)
            core.moment.append(loads.moment_C)
            s.force.append(loads.force_S)
            s.moment.append(loads.moment_S)
            total = total + loads.force
            stroke_left[s.name].append(compression - loads.extension)
        outs.add(nm.output(s.name, "spring_force"), total, "N")
    return stroke_left


def _add_aero(pb, problem: Problem, core: _BodyParts, straps, outward, outs) -> None:
    """Aerodynamic loads of each strap-on (``sepcasadi.model.aero``) and their outputs."""
    env = aero_assemble.aero_environment(pb, problem)
    for s in straps:
        d, dx = lateral_gaps(core, s)
        u_S = s.state.C_BL @ env.v_air_L + s.state.v_B
        loads = aero_assemble.strapon_aero(pb, problem, s.name, env, u_S, s.state.omega_B,
                                           outward[s.name], d, dx)
        s.force.append(loads.force_S)
        s.moment.append(loads.moment_S)
        for name, expr, unit in loads.outputs:
            outs.add(name, expr, unit)


def _add_attitude_outputs(parts: list[_BodyParts], outs: _Outputs) -> None:
    """3-2-1 Euler angles of each body relative to L (the variables of Eqs. 5-7), outputs only."""
    for b in parts:
        euler = euler321_from_dcm(b.state.C_BL)
        for k, angle in enumerate(("phi", "theta", "psi")):
            outs.add(nm.output(b.name, angle), euler[k], "rad")


def _add_conservation_outputs(parts: list[_BodyParts], outs: _Outputs) -> None:
    """Kinetic energy, linear and angular momentum (about the L origin) in L."""
    energy = 0
    momentum = ca.SX.zeros(3)
    angular = ca.SX.zeros(3)
    for b in parts:
        st = b.state
        v_L = st.C_BL.T @ st.v_B
        h_B = b.inertia @ st.omega_B
        energy = energy + 0.5 * b.mass * ca.dot(st.v_B, st.v_B) + 0.5 * ca.dot(st.omega_B, h_B)
        momentum = momentum + b.mass * v_L
        angular = angular + st.C_BL.T @ h_B + ca.cross(st.r_L, b.mass * v_L)
    outs.add(nm.system("kinetic_energy"), energy, "J")
    for i, axis in enumerate("xyz"):
        outs.add(nm.system(f"momentum_{axis}_L"), momentum[i], "kg m/s")
    for i, axis in enumerate("xyz"):
        outs.add(nm.system(f"angular_momentum_{axis}_L"), angular[i], "kg m^2/s")
