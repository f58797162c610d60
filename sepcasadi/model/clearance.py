"""Clearance between bodies: surface-to-surface distance.

Surfaces
--------
Each body is a solid of revolution about its x axis whose meridian profile
(station x, radius r) runs through five vertices::

    V0 (x_aft, 0)            centre of the aft face
    V1 (x_aft, r_aft)        aft rim (nozzle exit rim, or skirt edge)
    V2 (x_aft + L_aft, R)    base corner (aft frustum meets the cylinder)
    V3 (x_nose - L_nose, R)  shoulder (cylinder meets the nose cone)
    V4 (x_nose, 0)           nose tip

so an aft face, an aft frustum (a nozzle, or a skirt if r_aft > R), a
cylinder and a nose cone. Each segment or vertex is a *feature*, numbered
as in :data:`FEATURES`. For a nozzle protruding from a flat base the
frustum is the envelope of base corner and nozzle rim: it contains the real
nozzle and base (exact at both rings, where contact happens, and
conservative in between by at most the depth of the recess between them).

Exact part: :func:`signed_distance` is the exact signed distance from a
point to such a surface (or to any profile polygon, such as the plume cone):
the nearest surface point of a solid of revolution lies in the point's
meridian half-plane, so it is the 2-D distance from (axial station, radial
distance) to the profile polygon, negative inside.

Bound: strap-on A against body B. A is probed at stations x on its axis,
each carrying a sphere centred there; the station gap

    g(x) = D_B(P(x)) - rho(x)

is the exact distance from B to that sphere (negative: it overlaps B). The
spheres: on the cylinder the local radius; inside a taper that narrows away
from the cylinder (the nose cone, a nozzle frustum) the inscribed radius
``r(x) cos(h)`` (h: half-angle), the largest sphere centred there inside A;
at each part's end stations (tip, shoulder, base corner, aft rim) the
radius of that end's ring; on a flare (a skirt) the local radius. The union
of these spheres over the continuum of stations contains A (so the minimum
over it never exceeds A's true clearance) and equals A except for the caps
of the end spheres: over a taper next to a junction they bulge by at most
``R (1 - cos h)``, behind the aft face by up to ``r_aft``, and on a flare by
``r (1 - cos h)``. So: exact on cylinders and tapers away from their ends,
conservative by at most those bulges at them.

Sampling: the stations are every vertex station and the rest evenly spaced
within each part (:func:`station_counts`); within each part the argmin
station and its neighbours are refined by two steps of successive
parabolic interpolation (two more exact station gaps). Between samples the
continuous minimum could lie below the sampled one by at most
``h/2 * (1 + |d rho/dx|)`` (D_B is 1-Lipschitz; h the spacing); after the
refinement the excess measured at the hazard points is below 0.1 mm with
41 stations (tests/physics/test_clearance.py, against brute-force sampled
surfaces). The clearance is the minimum over all these station gaps; a
negative value is a collision. The expression is continuous and
differentiable almost everywhere (kinks where the nearest station, feature
or clamp switches), as the NLPs need.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca

from sepcasadi.model.rigid_body import BodyState

#: Feature labels, by index (index of a clearance "parts" output: 8 * a + b).
FEATURES: tuple[str, ...] = ("aft face", "aft rim", "aft frustum", "base corner",
                             "cylinder", "shoulder", "nose cone", "nose tip")
N_FEATURES = len(FEATURES)
_SEGMENT_FEATURES = (0, 2, 4, 6)


def feature_pair(code: float) -> tuple[str, str]:
    """(feature of A, feature of B) named by a clearance "parts" output value."""
    a, b = divmod(int(round(code)), N_FEATURES)
    return FEATURES[a], FEATURES[b]


_VERTEX_FEATURES = (0, 1, 3, 5, 7)
_BIG = 1.0e6  # [m] stands for "no candidate" in running minima


@dataclass(frozen=True)
class Profile:
    """Closed meridian polygon (x, r) from the axis back to the axis, with its features.

    ``edges`` holds per polygon edge what every distance query reuses:
    (start x, start r, dx, dr, 1 / length^2, dx / dr); build with :meth:`of`.
    """

    vertices: tuple[tuple[ca.SX, ca.SX], ...]
    vertex_features: tuple[int, ...]
    segment_features: tuple[int, ...]
    edges: tuple[tuple, ...] = ()

    @classmethod
    def of(cls, vertices: tuple, vertex_features: tuple[int, ...],
           segment_features: tuple[int, ...]) -> Profile:
        """A profile with its edge data."""
        edges = []
        for a, b in zip(vertices, vertices[1:] + vertices[:1], strict=True):
            ex, ey = b[0] - a[0], b[1] - a[1]
            edges.append((a[0], a[1], ex, ey, 1 / ca.fmax(ex * ex + ey * ey, 1e-24),
                          ex / ca.if_else(ey == 0, 1, ey)))
        return cls(tuple(vertices), vertex_features, segment_features, tuple(edges))


@dataclass(frozen=True)
class SurfaceParams:
    """Symbolic surface of one body (stations from its CG along its x axis) [m]."""

    x_aft: ca.SX
    x_nose: ca.SX
    radius: ca.SX
    nose_length: ca.SX
    aft_length: ca.SX | float = 0.0
    aft_radius: ca.SX | float | None = None

    @property
    def r_aft(self) -> ca.SX:
        """Radius of the aft rim [m] (the cylinder's when no frustum is given)."""
        return self.radius if self.aft_radius is None else self.aft_radius

    def parts(self) -> tuple[tuple, ...]:
        """(x_start, x_end, r_start, r_end, feature, shrink) of aft frustum, cylinder, nose.

        ``shrink`` scales the local radius to the radius of the largest sphere
        centred on the axis inside a taper that narrows away from the
        cylinder (the cosine of its half-angle); 1 on the cylinder and a flare.
        """
        x_base = self.x_aft + self.aft_length
        x_sh = self.x_nose - self.nose_length
        taper_a = self.radius - self.r_aft
        cos_a = self.aft_length / ca.sqrt(self.aft_length**2 + taper_a**2 + 1e-30)
        cos_n = self.nose_length / ca.sqrt(self.nose_length**2 + self.radius**2)
        return ((self.x_aft, x_base, self.r_aft, self.radius, 2,
                 ca.if_else(taper_a > 0, cos_a, 1)),
                (x_base, x_sh, self.radius, self.radius, 4, 1),
                (x_sh, self.x_nose, self.radius, 0, 6, cos_n))

    def profile(self) -> Profile:
        """The meridian polygon V0..V4 (module docstring)."""
        aft, cyl, nose = self.parts()
        verts = ((self.x_aft, 0), (self.x_aft, self.r_aft), (aft[1], self.radius),
                 (cyl[1], self.radius), (self.x_nose, 0))
        return Profile.of(verts, _VERTEX_FEATURES, _SEGMENT_FEATURES)

    def local_radius(self, x: ca.SX) -> ca.SX:
        """Radius [m] at station x (0 outside the body)."""
        r = 0
        for x0, x1, r0, r1, *_ in self.parts():
            lam = (x - x0) / ca.fmax(x1 - x0, 1e-12)
            r = ca.if_else((x >= x0) * (x <= x1), ca.fmax(r, r0 + lam * (r1 - r0)), r)
        return r


@dataclass(frozen=True)
class PlumeParams:
    """Keep-out cone of a body's plume: from its aft rim, opening aft [m, rad]."""

    surface: SurfaceParams
    half_angle: ca.SX
    length: ca.SX

    def profile(self) -> Profile:
        """Meridian polygon of the truncated cone (aft face, rim, flank, far end)."""
        s, x_end = self.surface, self.surface.x_aft - self.length
        r_end = s.r_aft + self.length * ca.tan(self.half_angle)
        verts = ((s.x_aft, 0), (s.x_aft, s.r_aft), (x_end, r_end), (x_end, 0))
        return Profile.of(verts, (0, 1, 1, 0), (0, 2, 0))


def _segment_sq(px: ca.SX, py: ca.SX, edge: tuple) -> tuple[ca.SX, ca.SX]:
    """Squared distance in a plane from (px, py) to an edge, and the unclamped foot parameter."""
    ax, ay, ex, ey, inv_l2 = edge[:5]
    t = ((px - ax) * ex + (py - ay) * ey) * inv_l2
    tc = ca.fmin(ca.fmax(t, 0), 1)
    dx, dy = px - ax - tc * ex, py - ay - tc * ey
    return dx * dx + dy * dy, t


def _inside(px: ca.SX, py: ca.SX, prof: Profile) -> ca.SX:
    """1 if (px, py), py >= 0, lies inside the closed polygon (even-odd rule), else 0.

    The parity of the crossings is their exclusive or (``!=`` of 0/1 values):
    the same value as ``fmod(sum, 2)`` without a library call.
    """
    parity = None
    for (a, b), edge in zip(zip(prof.vertices, prof.vertices[1:] + prof.vertices[:1],
                                strict=True), prof.edges, strict=True):
        if isinstance(a[1], int | float) and isinstance(b[1], int | float) and a[1] == b[1] == 0:
            continue  # an edge on the axis: no crossing for py >= 0
        straddles = (a[1] > py) != (b[1] > py)
        crossing = ca.logic_and(straddles, px < a[0] + (py - a[1]) * edge[5])
        parity = crossing if parity is None else parity != crossing
    return 0 if parity is None else parity


def profile_distance(qx: ca.SX, rho: ca.SX, prof: Profile,
                     feature: bool = True) -> tuple[ca.SX, ca.SX | None]:
    """Signed distance (negative inside) from meridian point (qx, rho), nearest feature.

    ``feature=False`` skips the feature (None), which costs a third of the rest.
    The nearest edge is found on squared distances and one square root taken
    (the same value: the square root is monotone and correctly rounded).
    """
    best, feat = _BIG * _BIG, 0
    for i, edge in enumerate(prof.edges[:len(prof.segment_features)]):  # not the axis
        d2, t = _segment_sq(qx, rho, edge)
        if feature:
            f = ca.if_else(t <= 0, prof.vertex_features[i],
                           ca.if_else(t >= 1, prof.vertex_features[i + 1],
                                      prof.segment_features[i]))
            feat = ca.if_else(d2 < best, f, feat)
        best = ca.fmin(d2, best)
    best = ca.sqrt(best)
    return ca.if_else(_inside(qx, rho, prof), -best, best), (feat if feature else None)


def signed_distance(point_L: ca.SX, body: BodyState, prof: Profile) -> tuple[ca.SX, ca.SX]:
    """Exact signed distance [m] from a point (L) to a body-fixed profile, and the feature."""
    q_B = body.C_BL @ (point_L - body.r_L)
    return profile_distance(q_B[0], ca.sqrt(q_B[1] ** 2 + q_B[2] ** 2 + 1e-30), prof)


def surface_distance(point_L: ca.SX, body: BodyState, surf: SurfaceParams) -> ca.SX:
    """Signed distance [m] from a point to a body's surface (negative inside)."""
    return signed_distance(point_L, body, surf.profile())[0]


def station_counts(lengths: tuple[float, float, float], n: int) -> tuple[int, int, int]:
    """Intervals per part (aft frustum, cylinder, nose) for n stations in all.

    Every part gets at least one interval (its two end stations), a part of
    non-zero length at least two; the rest are shared in proportion to length.
    """
    total = sum(lengths)
    base = [2 if L > 0 else 1 for L in lengths]
    spare = max(0, n - 1 - sum(base))
    extra = [int(spare * L / total) if total > 0 else 0 for L in lengths]
    return tuple(b + e for b, e in zip(base, extra, strict=True))


@dataclass(frozen=True)
class Probe:
    """Station gaps of strap-on A against a profile of body B: per-station and refined."""

    gap: ca.SX
    parts: ca.SX  # 8 * feature of A + feature of B at the minimum


@dataclass(frozen=True)
class _Axis:
    """A's axis in B's axes: the point at station x of A is ``q0 + x u`` (B frame, from B's CG)."""

    q0: ca.SX
    u: ca.SX

    @classmethod
    def of(cls, a: BodyState, b: BodyState) -> _Axis:
        C_B = b.C_BL
        return cls(C_B @ (a.r_L - b.r_L), C_B @ a.C_BL[0, :].T)


def _station_distance(ax: _Axis, x: ca.SX, prof: Profile, feature: bool = False):
    q = ax.q0 + x * ax.u
    return profile_distance(q[0], ca.sqrt(q[1] ** 2 + q[2] ** 2 + 1e-30), prof, feature)


def _station_gap(ax: _Axis, x: ca.SX, r: ca.SX, prof: Profile):
    return _station_distance(ax, x, prof)[0] - r


def _parabola_vertex(xl, gl, xc, gc, xr, gr) -> ca.SX:
    """Abscissa of the vertex of the parabola through three points xl < xc < xr.

    Clamped to [xl, xr]; xc where the parabola is not convex (or points coincide).
    """
    hl, hr = xc - xl, xr - xc
    ok_h = (hl > 1e-12) * (hr > 1e-12)
    d1 = (gc - gl) / ca.if_else(ok_h, hl, 1)
    d2 = (gr - gc) / ca.if_else(ok_h, hr, 1)
    curv = (d2 - d1) / ca.if_else(ok_h, xr - xl, 1)
    ok = ok_h * (curv > 1e-12)
    x = 0.5 * (xl + xc) - d1 / (2 * ca.if_else(ok, curv, 1))
    return ca.if_else(ok, ca.fmin(ca.fmax(x, xl), xr), xc)


def _part_candidates(ax: _Axis, part, m: int, prof, steps: int = 2) -> list[tuple]:
    """(gap, feature of A, station) at the part's stations and its refined points.

    End stations carry the full local radius (the sphere through the end
    ring), inner ones the inscribed radius ``shrink * r``. Refinement: from
    the argmin station and its neighbours (inscribed radii throughout, a
    smooth family), ``steps`` steps of successive parabolic interpolation,
    each one more exact station gap.
    """
    x0, x1, r0, r1, feat_a, shrink = part
    out, inner = [], []
    for j in range(m + 1):
        lam = j / m
        x = x0 + (x1 - x0) * lam
        d = _station_distance(ax, x, prof)[0]
        r = r0 + (r1 - r0) * lam
        inner.append(d - shrink * r)
        end = j in (0, m)
        fa = feat_a if not end else (feat_a - 1 if j == 0 else feat_a + 1)
        out.append((d - r if end else inner[-1], fa, x))
    if m < 2:
        return out
    best, idx = inner[0], 0
    for j in range(1, m + 1):
        idx = ca.if_else(inner[j] < best, j, idx)
        best = ca.fmin(inner[j], best)
    centre = ca.fmin(ca.fmax(idx, 1), m - 1)
    pick = [0] * 3
    for c in range(1, m):
        for i in range(3):
            pick[i] = pick[i] + ca.if_else(centre == c, inner[c - 1 + i], 0)
    # bracket in the part's unit coordinate: (l, c, r) with values
    br = [((centre - 1) / m, pick[0]), (centre / m, pick[1]), ((centre + 1) / m, pick[2])]
    for _ in range(steps):
        (xl, gl), (xc, gc), (xr, gr) = br
        lam = _parabola_vertex(xl, gl, xc, gc, xr, gr)
        x = x0 + (x1 - x0) * lam
        g = _station_gap(ax, x, shrink * (r0 + (r1 - r0) * lam), prof)
        out.append((g, feat_a, x))
        better, right = g < gc, lam > xc
        # keep the three points that bracket the smallest value
        br = [(ca.if_else(better, ca.if_else(right, xc, xl), ca.if_else(right, xl, lam)),
               ca.if_else(better, ca.if_else(right, gc, gl), ca.if_else(right, gl, g))),
              (ca.if_else(better, lam, xc), ca.if_else(better, g, gc)),
              (ca.if_else(better, ca.if_else(right, xr, xc), ca.if_else(right, lam, xr)),
               ca.if_else(better, ca.if_else(right, gr, gc), ca.if_else(right, g, gr)))]
    return out


def probe(a: BodyState, surf_a: SurfaceParams, b: BodyState, prof: Profile,
          counts: tuple[int, int, int]) -> Probe:
    """Clearance [m] of A from B's profile: min over probed station gaps, with the parts."""
    best, feat_a, x_best, ax = _BIG, 0, 0, _Axis.of(a, b)
    for part, m in zip(surf_a.parts(), counts, strict=True):
        for g, fa, x in _part_candidates(ax, part, m, prof):
            better = g < best
            feat_a = ca.if_else(better, fa, feat_a)
            x_best = ca.if_else(better, x, x_best)
            best = ca.fmin(g, best)
    feat_b = _station_distance(ax, x_best, prof, feature=True)[1]
    return Probe(best, N_FEATURES * feat_a + feat_b)


def station_clearances(
    a: BodyState, surf_a: SurfaceParams, b: BodyState, surf_b: SurfaceParams, n: int
) -> list[ca.SX]:
    """Surface gap [m] at each of ``n`` evenly spaced stations of body a from body b."""
    prof, ax = surf_b.profile(), _Axis.of(a, b)
    gaps = []
    for k in range(n):
        x_k = surf_a.x_aft + (surf_a.x_nose - surf_a.x_aft) * (k / (n - 1))
        gaps.append(_station_gap(ax, x_k, surf_a.local_radius(x_k), prof))
    return gaps


def clearance(a: BodyState, surf_a: SurfaceParams, b: BodyState, surf_b: SurfaceParams,
              n: int, lengths: tuple[float, float, float] | None = None) -> ca.SX:
    """Clearance [m] of body a from body b (see the module docstring).

    ``lengths`` are the nominal lengths of a's aft frustum, cylinder and nose
    that share out the ``n`` stations (default: from ``surf_a`` if numeric).
    """
    if lengths is None:
        lengths = nominal_lengths(surf_a)
    return probe(a, surf_a, b, surf_b.profile(), station_counts(lengths, n)).gap


def nominal_lengths(surf: SurfaceParams) -> tuple[float, float, float]:
    """Numeric part lengths of a surface given by numbers (DM or float)."""
    return tuple(float(ca.DM(p[1] - p[0])) for p in surf.parts())
