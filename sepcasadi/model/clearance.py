"""Clearance between bodies: surface-to-surface distance.

Each body is a body of revolution about its x axis: a cylinder of radius R
from a flat aft end at ``x_aft`` to ``x_nose``, whose last ``nose_length``
tapers linearly to a point (a cone). The clearance of strap-on A from body B
is

    min over stations k of A:  D_B(P_k) - r_A(x_k)

with P_k the k-th of ``n`` evenly spaced points on A's axis (the paper's
"suitable set of points"), r_A its local radius and D_B(P) the exact signed
distance from P to B's surface (negative inside B), computed in B's
meridian plane as the distance from (axial station, radial distance) to B's
profile polygon. A is thereby represented by the union of spheres of its
local radius along its axis, which contains A (capsule ends; at its cone the
spheres bulge by r (1/cos(half angle) - 1)), so per station the value never
exceeds the true gap: it is conservative. Sampling the stations is not: the
station gap is convex along A's cylinder (the distance to a convex body along
a line), so between two stations h apart the true minimum can lie below the
sampled one by at most ``h/2 * |d gap / dx|``, where the slope is the sine of
the angle between A's axis and B's surface at the nearest point (0 for
parallel bodies; ``clearance_stations`` sets h). A negative value is a
collision. The expression is continuous and differentiable almost everywhere
(kinks where the nearest station, edge or clamp switches), as the worst-case
NLP needs.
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


def _segment_distance(px: ca.SX, py: ca.SX, a: tuple, b: tuple) -> ca.SX:
    """Distance in a plane from (px, py) to the segment a-b."""
    ex, ey = b[0] - a[0], b[1] - a[1]
    t = ((px - a[0]) * ex + (py - a[1]) * ey) / ca.fmax(ex * ex + ey * ey, 1e-24)
    t = ca.fmin(ca.fmax(t, 0), 1)
    dx, dy = px - a[0] - t * ex, py - a[1] - t * ey
    return ca.sqrt(dx * dx + dy * dy)


def surface_distance(point_L: ca.SX, body: BodyState, surf: SurfaceParams) -> ca.SX:
    """Signed distance [m] from a point to a body's surface (negative inside)."""
    q_B = body.C_BL @ (point_L - body.r_L)
    qx, rho = q_B[0], ca.sqrt(q_B[1] ** 2 + q_B[2] ** 2)
    x_sh = surf.x_nose - surf.nose_length
    corners = ((surf.x_aft, 0), (surf.x_aft, surf.radius), (x_sh, surf.radius), (surf.x_nose, 0))
    dist = ca.fmin(ca.fmin(_segment_distance(qx, rho, corners[0], corners[1]),
                           _segment_distance(qx, rho, corners[1], corners[2])),
                   _segment_distance(qx, rho, corners[2], corners[3]))
    inside = (qx > surf.x_aft) * (qx < surf.x_nose) * (rho < surf.local_radius(qx))
    return ca.if_else(inside, -dist, dist)


def station_clearances(
    a: BodyState, surf_a: SurfaceParams, b: BodyState, surf_b: SurfaceParams, n: int
) -> list[ca.SX]:
    """Surface gap [m] at each of ``n`` stations of body a from body b."""
    gaps = []
    for k in range(n):
        x_k = surf_a.station(k, n)
        p_L = a.point_L(ca.vertcat(x_k, 0, 0))
        gaps.append(surface_distance(p_L, b, surf_b) - surf_a.local_radius(x_k))
    return gaps


def clearance(
    a: BodyState, surf_a: SurfaceParams, b: BodyState, surf_b: SurfaceParams, n: int
) -> ca.SX:
    """Clearance [m] of body a from body b: the minimum of the station gaps."""
    return ca.mmin(ca.vertcat(*station_clearances(a, surf_a, b, surf_b, n)))
