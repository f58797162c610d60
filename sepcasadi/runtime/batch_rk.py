"""Many trajectories in one compiled call: fixed-step RK4 on a non-uniform grid, chosen rows.

For Monte Carlo throughput the per-sample path holds no Python: one CasADi
Function ``p -> (X, F, L, H)`` integrates the model with the classical
fourth-order Runge-Kutta scheme on a fixed grid (``mapaccum`` over the
steps, so the generated C holds the right-hand side once), returns the
states ``X`` and rates ``F = f(t, x, p)`` on the grid (the rates are the
scheme's first stage: free), cheap *light* rows ``L`` on every grid point
and expensive *heavy* rows ``H`` (the clearances) on a subset of it; it is
compiled to C once (cached on disk by
:func:`~sepcasadi.runtime.compiler.cached_library`) and mapped over a
chunk of samples. A second Function evaluates rows at any time from the
bracketing grid samples (cubic Hermite state,
:func:`~sepcasadi.runtime.hermite.hermite_state`), also mapped, for the
vectorised refinement of events and minima (the study's post-processing).

Grid: uniform steps ``h`` except a band ``[band_lo, band_hi]`` of fine steps
``h_band`` where a sharp transition happens (the springs' end of stroke:
RK4's error across it falls like the step squared, not to the fourth
power). The grid, the band and the heavy subset are inputs: what they must
be for a given accuracy is measured by the caller, not assumed here.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import casadi as ca
import numpy as np

from sepcasadi.model.model import Model
from sepcasadi.runtime.compiled import require_compiler
from sepcasadi.runtime.compiler import FAST_OPT, LARGE_OPT, cached_library
from sepcasadi.runtime.hermite import hermite_state

TRAJ_NAME = "sepcasadi_rk_traj"
BETWEEN_NAME = "sepcasadi_rk_between"


def rk_grid(t_final: float, h: float, band: tuple[float, float] = (0.0, 0.0),
            h_band: float | None = None) -> np.ndarray:
    """Grid ``0 .. t_final``: steps about ``h`` outside ``band``, about ``h_band`` inside.

    Each piece is divided into equal steps no longer than asked; the band's
    ends are grid points.
    """
    lo, hi = (min(max(v, 0.0), t_final) for v in band)
    knots = [0.0, lo, hi, t_final]
    steps = [h, h_band or h, h]
    pts = [np.zeros(1)]
    for a, b, dt in zip(knots[:-1], knots[1:], steps, strict=True):
        if b > a:
            k = max(1, int(np.ceil((b - a) / dt - 1e-9)))
            pts.append(np.linspace(a, b, k + 1)[1:])
    return np.concatenate(pts)


def _syms(model: Model) -> tuple[ca.SX, ca.SX, ca.SX]:
    return (ca.SX.sym("t"), ca.SX.sym("x", model.f.size1_in(1)),
            ca.SX.sym("p", model.f.size1_in(2)))


def rows_function(model: Model, rows: Sequence[int], name: str) -> ca.Function:
    """``(t, x, p) -> outputs[rows]`` as an SX Function."""
    t, x, p = _syms(model)
    return ca.Function(name, [t, x, p], [model.outputs(t, x, p)[list(rows)]])


def rk4_step(model: Model) -> ca.Function:
    """``(x, [t, h], p) -> (x after one RK4 step, f(t, x, p))``."""
    t, x, p = _syms(model)
    h = ca.SX.sym("h")
    f = model.f
    k1 = f(t, x, p)
    k2 = f(t + h / 2, x + h / 2 * k1, p)
    k3 = f(t + h / 2, x + h / 2 * k2, p)
    k4 = f(t + h, x + h * k3, p)
    return ca.Function("rk4_step", [x, ca.vertcat(t, h), p],
                       [x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4), k1])


def trajectory_function(model: Model, grid: np.ndarray, light: Sequence[int],
                        heavy: Sequence[int], heavy_at: Sequence[int],
                        keep: Sequence[int]) -> ca.Function:
    """``p -> (X, F (nx, len(keep)), L (len(light), n), H (len(heavy), len(heavy_at)))``.

    ``n = len(grid)``; ``heavy_at``: grid indices of the heavy rows; ``keep``:
    grid indices where states and rates are returned.
    """
    n = len(grid)
    p = ca.MX.sym("p", model.f.size1_in(2))
    x0 = model.x0(p)
    step = rk4_step(model).mapaccum("rk4", n - 1, [0], [0])
    th = ca.DM(np.vstack([grid[:-1], np.diff(grid)]))
    xs, fs = step(x0, th, ca.repmat(p, 1, n - 1))
    X = ca.horzcat(x0, xs)
    F = ca.horzcat(fs, model.f(grid[-1], xs[:, -1], p))
    L = rows_function(model, light, "light").map(n)(ca.DM(grid).T, X, p)
    at = list(heavy_at)
    H = rows_function(model, heavy, "heavy").map(len(at))(ca.DM(grid[at]).T, X[:, at], p)
    X, F = X[:, list(keep)], F[:, list(keep)]
    return ca.Function(TRAJ_NAME, [p], [X, F, L, H], ["p"], ["X", "F", "L", "H"])


def between_function(model: Model, rows: Sequence[int]) -> ca.Function:
    """``(t, [ta, tb], xa, xb, fa, fb, p) -> outputs[rows]`` at the Hermite state at ``t``."""
    t, x, p = _syms(model)
    nx = x.numel()
    tab = ca.SX.sym("tab", 2)
    xa, xb, fa, fb = (ca.SX.sym(k, nx) for k in ("xa", "xb", "fa", "fb"))
    xt = hermite_state(t, tab[0], tab[1], xa, xb, fa, fb)
    y = model.outputs(t, xt, p)[list(rows)]
    return ca.Function(BETWEEN_NAME, [t, tab, xa, xb, fa, fb, p], [y])


def _source(fun: ca.Function) -> str:
    gen = ca.CodeGenerator(f"{fun.name()}.c")
    gen.add(fun)
    return gen.dump()


def compiled(fun: ca.Function, stem: str, large: bool = False) -> ca.Function:
    """``fun`` as compiled C, loaded with :func:`casadi.external` (compiled on a cache miss).

    Raises
    ------
    CompileError
        No compiler, or compiling failed.
    """
    lib, _ = cached_library(require_compiler(), stem,
                            {f"{stem}.c": (_source(fun), LARGE_OPT if large else FAST_OPT)})
    return ca.external(fun.name(), str(lib))


@dataclass(frozen=True)
class RKBatch:
    """The compiled trajectory and between-samples Functions of one model and grid."""

    grid: np.ndarray
    heavy_at: np.ndarray  # grid indices of the heavy rows
    keep: np.ndarray  # grid indices of the returned states and rates
    light: tuple[int, ...]
    heavy: tuple[int, ...]
    trajectory: ca.Function
    between_light: ca.Function
    between_heavy: ca.Function

    def run(self, P: np.ndarray) -> tuple[np.ndarray, ...]:
        """Samples ``P`` (m, n_p) -> X, F (m, len(keep), nx), L (m, nl, n), H (m, nh, n_heavy)."""
        m, n, k = len(P), len(self.grid), len(self.keep)
        out = self.trajectory.map(m).call([ca.DM(np.ascontiguousarray(P.T))])
        X, F, L, H = (o.full() for o in out)
        nx = X.shape[0]
        return (X.reshape(nx, m, k).transpose(1, 2, 0), F.reshape(nx, m, k).transpose(1, 2, 0),
                L.reshape(len(self.light), m, n).transpose(1, 0, 2),
                H.reshape(len(self.heavy), m, len(self.heavy_at)).transpose(1, 0, 2))


def rk_batch(model: Model, grid: np.ndarray, light: Sequence[int], heavy: Sequence[int],
             heavy_at: Sequence[int], keep: Sequence[int]) -> RKBatch:
    """Build and compile (cached) the Functions of :class:`RKBatch`.

    Raises
    ------
    CompileError
        No compiler, or compiling failed.
    """
    traj = trajectory_function(model, grid, light, heavy, heavy_at, keep)
    return RKBatch(np.asarray(grid, dtype=float), np.asarray(heavy_at, dtype=int),
                   np.asarray(keep, dtype=int),
                   tuple(light), tuple(heavy), compiled(traj, "rk_traj", large=True),
                   compiled(between_function(model, light), "rk_between_light"),
                   compiled(between_function(model, heavy), "rk_between_heavy", large=True))
