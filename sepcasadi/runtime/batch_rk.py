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
chunk of samples. For the vectorised refinement of events and minima (the
study's post-processing), :func:`hermite_states` gives states at any times
from the bracketing grid samples (numpy) and :func:`block_function` rows
at ``k`` times per sample, mapped over the samples.

Grid: pieces of uniform steps, fine where a sharp transition happens (the
springs' end of stroke: RK4's error across it falls like the step squared,
not to the fourth power). The grid and the heavy subset are inputs: what
they must be for a given accuracy is measured by the caller, not assumed
here.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from sepcasadi.model.model import Model
from sepcasadi.runtime.compiled import inline_min_max, require_compiler
from sepcasadi.runtime.compiler import FAST_OPT, LARGE_OPT, cached_library
from sepcasadi.runtime.hermite import hermite_state

TRAJ_NAME = "sepcasadi_rk_traj"


def rk_grid(t_final: float, h: float, pieces: Sequence[tuple[float, float]] = ()) -> np.ndarray:
    """Grid ``0 .. t_final``: steps about ``h_k`` up to ``t_k`` for each ``(t_k, h_k)`` of
    ``pieces`` (increasing ``t_k``), then about ``h``.

    Each piece is divided into equal steps no longer than asked; its end is
    a grid point.
    """
    knots = [0.0] + [min(max(t, 0.0), t_final) for t, _ in pieces] + [t_final]
    steps = [dt for _, dt in pieces] + [h]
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


def block_function(model: Model, rows: Sequence[int], k: int, name: str) -> ca.Function:
    """``(t (1, k), x (nx, k), p) -> outputs[rows] (len(rows), k)``: one sample, k times.

    Mapped over the samples of a chunk, the parameter vector is sent once per
    sample, not once per time.
    """
    t, x, p = _syms(model)
    inner = ca.Function(f"{name}_at", [t, x, p], [model.outputs(t, x, p)[list(rows)]])
    T, X, P = ca.MX.sym("t", 1, k), ca.MX.sym("x", x.numel(), k), ca.MX.sym("p", p.numel())
    return ca.Function(name, [T, X, P], [inner.map(k)(T, X, P)])


def hermite_states(grid: np.ndarray, X: np.ndarray, F: np.ndarray, s: np.ndarray,
                   t: np.ndarray) -> np.ndarray:
    """States of samples ``s`` at times ``t`` ((q,) each) from ``X, F`` (m, len(grid), nx).

    Cubic Hermite between the bracketing grid samples
    (:func:`~sepcasadi.runtime.hermite.hermite_state`), vectorised -> (q, nx).
    """
    t = np.clip(t, grid[0], grid[-1])
    j = np.clip(np.searchsorted(grid, t, side="right") - 1, 0, len(grid) - 2)
    ta, tb = grid[j][:, None], grid[j + 1][:, None]
    return hermite_state(t[:, None], ta, tb, X[s, j], X[s, j + 1], F[s, j], F[s, j + 1])


def compiled(fun: ca.Function, stem: str, large: bool = False) -> ca.Function:
    """``fun`` as compiled C, loaded with :func:`casadi.external` (compiled on a cache miss).

    Raises
    ------
    CompileError
        No compiler, or compiling failed.
    """
    return compiled_many([fun], stem, large)[fun.name()]


def compiled_many(funs: Sequence[ca.Function], stem: str,
                  large: bool = False) -> dict[str, ca.Function]:
    """Several Functions (distinct names) in one compiled library, by name.

    CasADi's fmin/fmax helpers are written as selections
    (:func:`~sepcasadi.runtime.compiled.inline_min_max`; the same values).

    Raises
    ------
    CompileError
        No compiler, or compiling failed.
    """
    gen = ca.CodeGenerator(f"{stem}.c")
    for fun in funs:
        gen.add(fun)
    text = inline_min_max(gen.dump(), required=False)  # as the output map's (see there)
    lib, _ = cached_library(require_compiler(), stem,
                            {f"{stem}.c": (text, LARGE_OPT if large else FAST_OPT)})
    return {f.name(): ca.external(f.name(), str(lib)) for f in funs}


def call_columns(fun: ca.Function, args: Sequence[np.ndarray]) -> list[np.ndarray]:
    """Evaluate ``fun`` on numpy arrays without conversion (``Function.buffer``).

    Each argument and result is given transposed: row j of the array is
    column j of the CasADi matrix (C order of a (cols, rows) array is the
    column-major order of (rows, cols)); dense inputs and outputs only.
    Converting through DM cost ~50 ns a number, more than the evaluation.
    """
    buf, run = fun.buffer()
    ins = [np.ascontiguousarray(a, dtype=float) for a in args]
    for i, a in enumerate(ins):
        if a.size != fun.nnz_in(i):
            raise ValueError(f"{fun.name()}: input {i} has {a.size} numbers, not {fun.nnz_in(i)}")
        buf.set_arg(i, memoryview(a))
    outs = [np.empty((fun.size2_out(i), fun.size1_out(i))) for i in range(fun.n_out())]
    for i, o in enumerate(outs):
        buf.set_res(i, memoryview(o))
    run()
    return outs


@dataclass(frozen=True)
class RKBatch:
    """The compiled trajectory Function of one model and grid (see module)."""

    grid: np.ndarray
    heavy_at: np.ndarray  # grid indices of the heavy rows
    keep: np.ndarray  # grid indices of the returned states and rates
    light: tuple[int, ...]
    heavy: tuple[int, ...]
    trajectory: ca.Function
    parallel: int = 1  # threads of the map over samples (CasADi "thread" map)
    _maps: dict[int, ca.Function] = field(default_factory=dict, repr=False, compare=False)

    def mapped(self, m: int) -> ca.Function:
        """The trajectory Function mapped over ``m`` samples (built once per size: ~0.3 s)."""
        if m not in self._maps:
            self._maps[m] = (self.trajectory.map(m, "thread", self.parallel) if self.parallel > 1
                             else self.trajectory.map(m))
        return self._maps[m]

    def run(self, P: np.ndarray) -> tuple[np.ndarray, ...]:
        """Samples ``P`` (m, n_p) -> X, F (m, len(keep), nx), L (m, nl, n), H (m, nh, n_heavy)."""
        m, n, k = len(P), len(self.grid), len(self.keep)
        X, F, L, H = call_columns(self.mapped(m), [P])
        nx = X.shape[1]
        return (X.reshape(m, k, nx), F.reshape(m, k, nx),
                L.reshape(m, n, len(self.light)).transpose(0, 2, 1),
                H.reshape(m, len(self.heavy_at), len(self.heavy)).transpose(0, 2, 1))


def rk_batch(model: Model, grid: np.ndarray, light: Sequence[int], heavy: Sequence[int],
             heavy_at: Sequence[int], keep: Sequence[int], parallel: int = 1) -> RKBatch:
    """Build and compile (cached) the trajectory Function of :class:`RKBatch`.

    Raises
    ------
    CompileError
        No compiler, or compiling failed.
    """
    traj = trajectory_function(model, grid, light, heavy, heavy_at, keep)
    return RKBatch(np.asarray(grid, dtype=float), np.asarray(heavy_at, dtype=int),
                   np.asarray(keep, dtype=int), tuple(light), tuple(heavy),
                   compiled(traj, "rk_traj"), parallel)
