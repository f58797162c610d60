"""A cheap lower bound on the clearance between two bodies: axis segments minus radii.

Each body lies inside the capsule of its largest radius ``R = max(radius,
r_aft)`` around its axis segment ``[x_aft, x_nose]``. So B's signed surface
distance at a point P is at least ``dist(P, axis_B) - R_B`` (outside B: the
capsule contains B; inside B: the depth is at most ``R_B`` minus P's
radial distance), and every station gap of
:func:`~sepcasadi.model.clearance.clearance` (a station on A's axis segment,
a sphere of radius at most ``R_A``) is at least::

    bound = dist(axis segment A, axis segment B) - R_A - R_B

About 100 operations against about 20,000 for the exact 41-station
clearance: what a culling of exact clearances can use (issue 18, lever 2).
:data:`MARGIN` is subtracted for rounding (parallel cylinders side by side
are an equality case).

The distance is exact: in B's axes, B's axis is the x axis and A's is
``q(s) = q0 + s u`` (``|u| = 1``); ``d(s)^2 = h(q_x(s))^2 + q_y^2 + q_z^2``
(``h`` the distance to ``[t0, t1]``) is convex and continuously
differentiable in ``s``, so its minimum over ``[s0, s1]`` is at an end or at
a stationary point of one of its three quadratic pieces; the bound takes
the least of ``d`` at these five values of ``s`` (clamped).
"""

from __future__ import annotations

import casadi as ca

from sepcasadi.model.clearance import SurfaceParams
from sepcasadi.model.rigid_body import BodyState

#: [m] subtracted from the bound so that rounding never lifts it above the clearance
MARGIN = 1e-9


def largest_radius(surf: SurfaceParams) -> ca.SX:
    """Largest radius [m] of a body: its cylinder's or its aft rim's."""
    return ca.fmax(surf.radius, surf.r_aft)


def axis_distance(a: BodyState, surf_a: SurfaceParams, b: BodyState,
                  surf_b: SurfaceParams) -> ca.SX:
    """Distance [m] between the two bodies' axis segments ``[x_aft, x_nose]``."""
    C_B = b.C_BL
    q0 = C_B @ (a.r_L - b.r_L)
    u = C_B @ a.C_BL[0, :].T
    s0, s1, t0, t1 = surf_a.x_aft, surf_a.x_nose, surf_b.x_aft, surf_b.x_nose
    uu = u[0] ** 2 + u[1] ** 2 + u[2] ** 2  # 1 up to the quaternion's rounding
    ur = u[1] ** 2 + u[2] ** 2
    s_mid = -(q0[1] * u[1] + q0[2] * u[2]) / ca.fmax(ur, 1e-300)
    candidates = (s0, s1, s_mid, (t0 - q0[0]) * u[0] / uu - (q0[1] * u[1] + q0[2] * u[2]) / uu,
                  (t1 - q0[0]) * u[0] / uu - (q0[1] * u[1] + q0[2] * u[2]) / uu)
    best = None
    for s in candidates:
        s = ca.fmin(ca.fmax(s, s0), s1)
        q = q0 + s * u
        h = ca.fmax(ca.fmax(t0 - q[0], q[0] - t1), 0)
        d = ca.sqrt(h * h + q[1] ** 2 + q[2] ** 2)
        best = d if best is None else ca.fmin(best, d)
    return best


def clearance_bound(a: BodyState, surf_a: SurfaceParams, b: BodyState,
                    surf_b: SurfaceParams) -> ca.SX:
    """Lower bound [m] on ``clearance(a, surf_a, b, surf_b, n)`` for every ``n`` (module)."""
    return (axis_distance(a, surf_a, b, surf_b) - largest_radius(surf_a)
            - largest_radius(surf_b) - MARGIN)
