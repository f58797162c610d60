"""Clearance histories in numpy, vectorised over the output times (the baseline's outputs).

Written from the definition in :mod:`sepcasadi.model.clearance` (its module
docstring), without CasADi: each body is a solid of revolution whose
meridian profile runs aft face - aft frustum - cylinder - nose cone; a
strap-on A is probed at stations on its axis, each carrying a sphere
(the local radius at each part's two end stations, the inscribed radius
``r cos(half-angle)`` of a taper narrowing away from the cylinder inside a
part), the station gap being the exact distance from B's surface to the
sphere's centre minus its radius; within each part the smallest inner gap
and its neighbours start two steps of successive parabolic interpolation,
each one more station gap. The clearance is the smallest of them all.

What a competent numpy author writes: every station of every output time
in one array, shape (n_times, n_stations), the refinement as whole-array
steps; no Python loop over times. The distance to the profile is the
distance to its four segments, negated inside; "inside" is tested here as
``x_aft <= x <= x_nose and rho <= r(x)`` (the profile is a radius function
of the station), not by the CasADi model's ray crossings: the two agree
except on the surface itself, where the distance is zero either way.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .algebra import N_STATE, ParamReader

_BIG = 1.0e6


@dataclass(frozen=True)
class SurfaceNp:
    """A body's surface [m]: stations from its CG along its x axis."""

    x_aft: float
    x_nose: float
    radius: float
    nose_length: float
    aft_length: float
    aft_radius: float

    @classmethod
    def read(cls, r: ParamReader, prefix: str) -> SurfaceNp:
        """The surface parameters ``<prefix>.surface.*``."""
        return cls(*(r.scalar(f"{prefix}.surface.{k}") for k in (
            "x_aft", "x_nose", "radius", "nose_length", "aft_length", "aft_radius")))

    def vertices(self) -> np.ndarray:
        """Meridian profile (x, r): aft face centre, aft rim, base corner, shoulder, tip."""
        x_base, x_sh = self.x_aft + self.aft_length, self.x_nose - self.nose_length
        return np.array([[self.x_aft, 0.0], [self.x_aft, self.aft_radius],
                         [x_base, self.radius], [x_sh, self.radius], [self.x_nose, 0.0]])

    def parts(self) -> list[tuple[float, float, float, float, float]]:
        """(x start, x end, r start, r end, inscribed-radius factor) of frustum, cylinder, nose."""
        x_base, x_sh = self.x_aft + self.aft_length, self.x_nose - self.nose_length
        taper = self.radius - self.aft_radius
        aft = self.aft_length / np.sqrt(self.aft_length ** 2 + taper ** 2 + 1e-30) \
            if taper > 0 else 1.0
        nose = self.nose_length / np.hypot(self.nose_length, self.radius)
        return [(self.x_aft, x_base, self.aft_radius, self.radius, aft),
                (x_base, x_sh, self.radius, self.radius, 1.0),
                (x_sh, self.x_nose, self.radius, 0.0, nose)]

    def lengths(self) -> tuple[float, float, float]:
        """Lengths of frustum, cylinder and nose [m]."""
        return tuple(x1 - x0 for x0, x1, *_ in self.parts())


def interval_counts(lengths: tuple[float, ...], n: int) -> list[int]:
    """Intervals per part for ``n`` stations: at least 1 (2 if the part has length),
    the rest shared in proportion to length (rounded down)."""
    total = sum(lengths)
    base = [2 if length > 0 else 1 for length in lengths]
    spare = max(0, n - 1 - sum(base))
    return [b + (int(spare * length / total) if total > 0 else 0)
            for b, length in zip(base, lengths, strict=True)]


def dcm_batch(q: np.ndarray) -> np.ndarray:
    """C_BL (maps L to B) of quaternions ``q`` (n, 4), scalar first, normalised: (n, 3, 3)."""
    w, x, y, z = (q / np.linalg.norm(q, axis=1, keepdims=True)).T
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y)], -1),
        np.stack([2 * (x * y - w * z), 1 - 2 * (x * x + z * z), 2 * (y * z + w * x)], -1),
        np.stack([2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)], -1),
    ], 1)


def profile_distance(qx: np.ndarray, rho: np.ndarray, surf: SurfaceNp) -> np.ndarray:
    """Signed distance (negative inside) from meridian points (qx, rho) to the profile."""
    v = surf.vertices()
    best2 = np.full(qx.shape, _BIG * _BIG)
    for a, b in zip(v[:-1], v[1:], strict=True):
        e = b - a
        t = np.clip(((qx - a[0]) * e[0] + (rho - a[1]) * e[1]) / max(e @ e, 1e-24), 0.0, 1.0)
        best2 = np.minimum(best2, (qx - a[0] - t * e[0]) ** 2 + (rho - a[1] - t * e[1]) ** 2)
    r_at = np.interp(qx, v[1:, 0], v[1:, 1])  # the radius function over the frustum .. nose
    inside = (qx >= v[0, 0]) & (qx <= v[-1, 0]) & (rho <= r_at)
    d = np.sqrt(best2)
    return np.where(inside, -d, d)


@dataclass(frozen=True)
class AxisNp:
    """A's axis in B's axes at every time: station x of A is at ``q0 + x u`` (n, 3)."""

    q0: np.ndarray
    u: np.ndarray

    def distance(self, x: np.ndarray, surf_b: SurfaceNp) -> np.ndarray:
        """Distance from B's profile of A's axis points at stations ``x`` (n, k)."""
        q = self.q0[:, None, :] + x[..., None] * self.u[:, None, :]
        return profile_distance(q[..., 0], np.sqrt(q[..., 1] ** 2 + q[..., 2] ** 2 + 1e-30),
                                surf_b)


def axis_in(r_a: np.ndarray, C_a: np.ndarray, r_b: np.ndarray, C_b: np.ndarray) -> AxisNp:
    """A's axis in B's axes from positions (n, 3) and DCMs (n, 3, 3)."""
    return AxisNp(np.einsum("nij,nj->ni", C_b, r_a - r_b), np.einsum("nij,nj->ni", C_b, C_a[:, 0]))


def _vertex(bl: np.ndarray, bc: np.ndarray, br: np.ndarray) -> np.ndarray:
    """Abscissa of the parabola's vertex through (x, g) brackets (each (2, n)), clamped."""
    (xl, gl), (xc, gc), (xr, gr) = bl, bc, br
    hl, hr = xc - xl, xr - xc
    ok_h = (hl > 1e-12) & (hr > 1e-12)
    d1 = (gc - gl) / np.where(ok_h, hl, 1.0)
    d2 = (gr - gc) / np.where(ok_h, hr, 1.0)
    curv = (d2 - d1) / np.where(ok_h, xr - xl, 1.0)
    ok = ok_h & (curv > 1e-12)
    x = 0.5 * (xl + xc) - d1 / (2 * np.where(ok, curv, 1.0))
    return np.where(ok, np.clip(x, xl, xr), xc)


def _part_minimum(ax: AxisNp, part: tuple, m: int, surf_b: SurfaceNp, steps: int = 2
                  ) -> np.ndarray:
    """Smallest station gap of one part of A at every time (n,)."""
    x0, x1, r0, r1, shrink = part
    lam = np.arange(m + 1) / m
    d = ax.distance(np.broadcast_to(x0 + (x1 - x0) * lam, (len(ax.q0), m + 1)), surf_b)
    r = r0 + (r1 - r0) * lam
    inner = d - shrink * r
    ends = d[:, [0, m]] - r[[0, m]]
    best = np.minimum(ends.min(axis=1), inner[:, 1:m].min(axis=1) if m > 1 else _BIG)
    if m < 2:
        return best
    rows = np.arange(len(inner))
    c = np.clip(np.argmin(inner, axis=1), 1, m - 1)
    br = [np.stack([(c + k) / m, inner[rows, c + k]]) for k in (-1, 0, 1)]
    for _ in range(steps):
        lam_new = _vertex(*br)
        g = ax.distance((x0 + (x1 - x0) * lam_new)[:, None], surf_b)[:, 0] \
            - shrink * (r0 + (r1 - r0) * lam_new)
        best = np.minimum(best, g)
        (xl, gl), (xc, gc), (xr, gr) = br
        better, right = g < gc, lam_new > xc
        new = np.stack([lam_new, g])
        br = [np.where(better, np.where(right, br[1], br[0]), np.where(right, br[0], new)),
              np.where(better, new, br[1]),
              np.where(better, np.where(right, br[2], br[1]), np.where(right, new, br[2]))]
    return best


def clearance_history(ax: AxisNp, surf_a: SurfaceNp, surf_b: SurfaceNp,
                      counts: list[int]) -> np.ndarray:
    """Clearance [m] of A from B at every time (n,)."""
    return np.min([_part_minimum(ax, part, m, surf_b)
                   for part, m in zip(surf_a.parts(), counts, strict=True)], axis=0)


@dataclass(frozen=True)
class ClearancesNp:
    """Every strap-on's clearance to the core and to every later strap-on, over time.

    Build with :meth:`of`; call on the states (n_times, n_state) of the
    numpy model's layout (core first, 13 per body).
    """

    surfaces: tuple[SurfaceNp, ...]  # core first
    counts: tuple[tuple[int, ...], ...]  # per strap-on
    strapons: tuple[str, ...]

    @classmethod
    def of(cls, names, values, strapons: tuple[str, ...], nominal: dict[str, SurfaceNp],
           n_stations: int) -> ClearancesNp:
        """Surfaces read from ``p`` (names, values); station counts from the ``nominal``
        surfaces (by strap-on name) and ``n_stations`` (``simulation.clearance_stations``)."""
        r = ParamReader(names, values)
        surfs = (SurfaceNp.read(r, "core"), *(SurfaceNp.read(r, f"strapons.{s}")
                                              for s in strapons))
        counts = tuple(tuple(interval_counts(nominal[s].lengths(), n_stations))
                       for s in strapons)
        return cls(surfs, counts, tuple(strapons))

    @classmethod
    def from_model(cls, problem, model, p: np.ndarray | None = None) -> ClearancesNp:
        """From a problem and its CasADi model's parameter table (``p``: nominal)."""
        p = model.params.nominal() if p is None else p
        keys = ("x_aft", "x_nose", "radius", "nose_length", "aft_length", "r_aft")
        nominal = {s: SurfaceNp(*(getattr(problem.strapons[s].surface, k) for k in keys))
                   for s in model.strapon_names}
        return cls.of(model.params.names, p, model.strapon_names, nominal,
                      problem.simulation.clearance_stations)

    def __call__(self, X: np.ndarray) -> dict[tuple[str, str], np.ndarray]:
        """``{(strap-on, "core" or other strap-on): clearance history}``."""
        bodies = [(X[:, N_STATE * i:N_STATE * i + 3],
                   dcm_batch(X[:, N_STATE * i + 6:N_STATE * i + 10]))
                  for i in range(len(self.surfaces))]
        out = {}
        for i, s in enumerate(self.strapons, start=1):
            out[(s, "core")] = clearance_history(axis_in(*bodies[i], *bodies[0]),
                                                 self.surfaces[i], self.surfaces[0],
                                                 self.counts[i - 1])
            for j in range(i + 1, len(self.surfaces)):
                out[(s, self.strapons[j - 1])] = clearance_history(
                    axis_in(*bodies[i], *bodies[j]), self.surfaces[i], self.surfaces[j],
                    self.counts[i - 1])
        return out
