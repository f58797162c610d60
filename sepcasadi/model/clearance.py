"""Clearance between bodies: surface-to-surface distance.

Each body is a cylinder of radius R along its x axis, from ``x_aft`` to
``x_nose``, whose last ``nose_length`` tapers linearly to a point (a cone).
It is represented as the union of spheres centred on its axis with the local
radius r(x) (for the cylinder this is a capsule: it adds hemispherical caps
at the ends; for the cone it bulges by r (1 - cos(half angle))). The
clearance of strap-on A from body B is

    min over stations k of A:  |P_k - Q_B(P_k)| - r_A(x_k) - r_B(Q_B(P_k))

with P_k the k-th of ``n`` evenly spaced points on A's axis (the paper's
"suitable set of points") and Q_B(P) the point of B's axis segment nearest
to P (a clamped projection). Because the union of spheres contains the true
surface, the value underestimates the true gap near ends and cones (it is
conservative there); between stations the min of a convex function is
sampled, which can overestimate by at most ``h/2 * sin(angle between the
axes)`` for station spacing h. A negative value is a collision. The
expression is continuous and differentiable almost everywhere (kinks only
where the nearest station or the clamp switches), as the worst-case NLP
needs.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca

from sepcasadi.model.rigid_body import BodyState


@dataclass(frozen=True)
class SurfaceParams:
    """Symbolic surface of one body."""

    x_aft: ca.SX
    x_nose: ca.SX
    radius: ca.SX
    nose_length: ca.SX

    def local_radius(self, x: ca.SX) -> ca.SX:
        """Radius [m] at station x (linear taper over the nose cone)."""
        x_shoulder = self.x_nose - self.nose_length
        cone = self.radius * (self.x_nose - x) / ca.fmax(self.nose_length, 1e-12)
        return ca.if_else(x > x_shoulder, ca.fmax(cone, 0), self.radius)

    def station(self, k: int, n: int) -> ca.SX:
        """The k-th of n evenly spaced stations from aft end to nose tip [m]."""
        return self.x_aft + (self.x_nose - self.x_aft) * (k / (n - 1))


def axis_distance(point_L: ca.SX, body: BodyState, surf: SurfaceParams) -> tuple[ca.SX, ca.SX]:
    """Distance [m] from a point to a body's axis segment, and the nearest station."""
    q_B = body.C_BL @ (point_L - body.r_L)
    x_near = ca.fmin(ca.fmax(q_B[0], surf.x_aft), surf.x_nose)
    diff = q_B - ca.vertcat(x_near, 0, 0)
    return ca.sqrt(ca.dot(diff, diff)), x_near


def station_clearances(
    a: BodyState, surf_a: SurfaceParams, b: BodyState, surf_b: SurfaceParams, n: int
) -> list[ca.SX]:
    """Surface gap [m] at each of ``n`` stations of body a from body b."""
    gaps = []
    for k in range(n):
        x_k = surf_a.station(k, n)
        p_L = a.point_L(ca.vertcat(x_k, 0, 0))
        dist, x_near = axis_distance(p_L, b, surf_b)
        gaps.append(dist - surf_a.local_radius(x_k) - surf_b.local_radius(x_near))
    return gaps


def clearance(
    a: BodyState, surf_a: SurfaceParams, b: BodyState, surf_b: SurfaceParams, n: int
) -> ca.SX:
    """Clearance [m] of body a from body b: the minimum of the station gaps."""
    return ca.mmin(ca.vertcat(*station_clearances(a, surf_a, b, surf_b, n)))
