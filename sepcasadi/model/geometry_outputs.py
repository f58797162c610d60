"""Geometry outputs of the model: clearances, gaps, traces and the hazard indicators.

Per strap-on ``s`` (names from :mod:`sepcasadi.names`):

- ``names.clearance(s)`` [m]: clearance to the core (:mod:`.clearance`);
  ``names.output(s, "clearance_parts")`` [-]: the feature pair achieving it,
  ``8 * feature_of_s + feature_of_core`` (labels: ``clearance.FEATURES``);
- ``names.clearance(a, b)`` [m]: clearance between strap-ons a and b, and
  ``names.clearance_parts(a, b)`` [-] the feature pair achieving it
  (``8 * feature_of_a + feature_of_b``);
- ``names.output(s, "clearance_plume")`` [m] (only with ``analysis.plume``):
  clearance to the core's plume keep-out cone, negative inside it;
- ``names.output(s, "spring_stroke_left")`` [m] (only with springs): the
  largest ``compression - extension`` of its springs, positive while any
  spring is still within its stroke (in contact), zero at the end of stroke;
- ``names.output(s, "clear_margin")`` [m]: how far the nose tip is aft of
  the core's aft-most station (its aft face, core axes) beyond
  ``analysis.clear_distance``: positive once the strap-on is clear;
- ``gap_opened``, ``fall_aft`` [m]: opened lateral gap and longitudinal
  fall of the CG; ``gap_cg``, ``gap_fwd``, ``gap_aft`` [m]: lateral surface
  gaps at the CG, shoulder and aft stations (as parallel cylinders);
  ``trace_nose_x``, ``trace_nose_r``, ``trace_aft_x``, ``trace_aft_r`` [m]:
  nose tip and aft end in core axes (along the axis and outward);
  ``opening_angle`` [rad]: the strap-on axis from the core's, positive nose
  out, in the separation plane.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Protocol

import casadi as ca

from sepcasadi import names
from sepcasadi.model.clearance import (
    PlumeParams,
    SurfaceParams,
    nominal_lengths,
    probe,
    station_counts,
)
from sepcasadi.model.parameters import ParameterBuilder
from sepcasadi.problem.schema import Problem, Surface

AddOutput = Callable[[str, ca.SX, str], None]


class _Part(Protocol):
    """What this module reads of a body being assembled (build._BodyParts)."""

    name: str
    cg_L0: ca.SX
    surface: SurfaceParams
    state: object


def surface_params(pb: ParameterBuilder, prefix: str, s: Surface) -> SurfaceParams:
    """Parameters ``<prefix>.surface.*`` of one body's surface."""
    pre = f"{prefix}.surface"
    return SurfaceParams(
        x_aft=pb.scalar(f"{pre}.x_aft", s.x_aft, "m"),
        x_nose=pb.scalar(f"{pre}.x_nose", s.x_nose, "m"),
        radius=pb.scalar(f"{pre}.radius", s.radius, "m"),
        nose_length=pb.scalar(f"{pre}.nose_length", s.nose_length, "m"),
        aft_length=pb.scalar(f"{pre}.aft_length", s.aft_length, "m"),
        aft_radius=pb.scalar(f"{pre}.aft_radius", s.r_aft, "m"),
    )


def relative_C(core: _Part, s: _Part, offset_S: ca.SX) -> ca.SX:
    """Position of a strap-on point relative to the core CG, core axes [m]."""
    return core.state.C_BL @ (s.state.point_L(offset_S) - core.state.r_L)


def lateral_gaps(core: _Part, s: _Part) -> tuple[ca.SX, ca.SX]:
    """Opened lateral gap d and longitudinal fall dx of the strap-on CG [m]."""
    rel = relative_C(core, s, ca.SX.zeros(3))
    rel0 = s.cg_L0 - core.cg_L0
    rho = ca.sqrt(rel[1] ** 2 + rel[2] ** 2)
    rho0 = ca.sqrt(rel0[1] ** 2 + rel0[2] ** 2)
    return rho - rho0, -(rel[0] - rel0[0])


def _counts(problem: Problem, name: str) -> tuple[int, int, int]:
    surf = problem.strapons[name].surface
    lengths = nominal_lengths(SurfaceParams(surf.x_aft, surf.x_nose, surf.radius,
                                            surf.nose_length, surf.aft_length, surf.r_aft))
    return station_counts(lengths, problem.simulation.clearance_stations)


def add_geometry_outputs(pb: ParameterBuilder, problem: Problem, core: _Part,
                         straps: list, outward: dict, add: AddOutput,
                         stroke_left: dict[str, list] | None = None) -> None:
    """Add every geometry output (module docstring) through ``add(name, expr, unit)``.

    ``stroke_left`` maps a strap-on to the ``compression - extension``
    expressions of its springs (absent or empty: no spring output).
    """
    core_prof = core.surface.profile()
    for s in straps:
        pr = probe(s.state, s.surface, core.state, core_prof, _counts(problem, s.name))
        add(names.clearance(s.name), pr.gap, "m")
        add(names.clearance_parts(s.name), pr.parts, "-")
    for i, a in enumerate(straps):
        for b in straps[i + 1:]:
            pr = probe(a.state, a.surface, b.state, b.surface.profile(),
                       _counts(problem, a.name))
            add(names.clearance(a.name, b.name), pr.gap, "m")
            add(names.clearance_parts(a.name, b.name), pr.parts, "-")
    _add_hazard_indicators(pb, problem, core, straps, add, stroke_left or {})
    _add_gaps_and_traces(core, straps, outward, add)


def _add_hazard_indicators(pb, problem: Problem, core, straps, add, stroke_left) -> None:
    ana = problem.analysis
    clear = pb.scalar("analysis.clear_distance", ana.clear_distance, "m")
    plume = None
    if ana.plume is not None:
        plume = PlumeParams(
            core.surface,
            pb.scalar("analysis.plume.half_angle", math.radians(ana.plume.half_angle_deg), "rad"),
            pb.scalar("analysis.plume.length", ana.plume.length, "m"))
    for s in straps:
        if plume is not None:
            pr = probe(s.state, s.surface, core.state, plume.profile(), _counts(problem, s.name))
            add(names.output(s.name, "clearance_plume"), pr.gap, "m")
        margins = stroke_left.get(s.name, [])
        if margins:
            worst = margins[0]
            for m in margins[1:]:
                worst = ca.fmax(worst, m)
            add(names.output(s.name, "spring_stroke_left"), worst, "m")
        nose_x = relative_C(core, s, ca.vertcat(s.surface.x_nose, 0, 0))[0]
        add(names.output(s.name, "clear_margin"), core.surface.x_aft - nose_x - clear, "m")


def _add_gaps_and_traces(core, straps, outward, add) -> None:
    r_core = core.surface.radius
    for s in straps:
        e = outward[s.name]
        shoulder = s.surface.x_nose - s.surface.nose_length
        d, dx = lateral_gaps(core, s)
        add(names.output(s.name, "gap_opened"), d, "m")
        add(names.output(s.name, "fall_aft"), dx, "m")
        for label, x_st in (("cg", 0), ("fwd", shoulder), ("aft", s.surface.x_aft)):
            rel = relative_C(core, s, ca.vertcat(x_st, 0, 0))
            rho = ca.sqrt(rel[1] ** 2 + rel[2] ** 2)
            add(names.output(s.name, f"gap_{label}"), rho - r_core - s.surface.radius, "m")
        for label, x_st in (("aft", s.surface.x_aft), ("nose", s.surface.x_nose)):
            rel = relative_C(core, s, ca.vertcat(x_st, 0, 0))
            add(names.output(s.name, f"trace_{label}_x"), rel[0], "m")
            add(names.output(s.name, f"trace_{label}_r"), ca.dot(rel, e), "m")
        axis_C = core.state.C_BL @ s.state.C_BL.T @ ca.DM([1.0, 0.0, 0.0])
        add(names.output(s.name, "opening_angle"),
            ca.atan2(ca.dot(axis_C, e), axis_C[0]), "rad")
