"""The RK4 trajectories of :mod:`~sepcasadi.runtime.batch_rk` on 8 samples at once (SIMD).

Same scheme, grid, rows and results as :class:`~sepcasadi.runtime.batch_rk.RKBatch`
(:meth:`LaneBatch.run` returns the same arrays), but every Function the
trajectory evaluates (initial state, RK4 step, rate, light and heavy rows)
is a lane kernel (:func:`~sepcasadi.runtime.simd.lane_kernel`: CasADi's
statements in ``omp simd`` loops over 8 samples), driven by a small C loop
over the grid (:data:`DRIVER`) called through :mod:`ctypes` (which releases
the GIL: ``parallel`` threads take contiguous parts of a chunk).

Build: :func:`~sepcasadi.runtime.simd.native_opt` (``-O3 -march=native
-fopenmp-simd -fno-math-errno`` if the compiler accepts them, else the
scalar ``-O2``: the same statements one lane after another, the same
numbers). The library is cached like every other
(:func:`~sepcasadi.runtime.compiler.cached_library`); its key holds the
flags and, for the native build, what ``-march=native`` means here.

Measured (``benchmarks/bench_kernels.py``): see ``benchmarks/README.md``.
"""

from __future__ import annotations

import ctypes
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from sepcasadi.errors import CompileError
from sepcasadi.model.model import Model
from sepcasadi.runtime.batch_rk import rk4_step
from sepcasadi.runtime.compiled import require_compiler
from sepcasadi.runtime.compiler import Compiler, cached_library
from sepcasadi.runtime.simd import LANES, NATIVE_OPT, lane_kernel, native_opt, native_target

DRIVER_NAME = "sepcasadi_lane_traj"
KERNELS = ("x0", "step", "rate", "light", "heavy")
DRIVER = """/* {native} */
#include <string.h>
#define L {lanes}
#define NX {nx}
#define NP {n_p}
#define NL {nl}
#define NH {nh}
typedef const double* const* lane_in;
typedef double* const* lane_out;
void lane_x0(lane_in, lane_out);
void lane_step(lane_in, lane_out);
void lane_rate(lane_in, lane_out);
void lane_light(lane_in, lane_out);
void lane_heavy(lane_in, lane_out);

static void put(double* dst, long stride, const double* src, int rows, int used) {{
  int s, j;
  for (s = 0; s < used; ++s)
    for (j = 0; j < rows; ++j) dst[s * stride + j] = src[j * L + s];
}}

/* samples P (m, NP) -> X, F (m, nkeep, NX), Y (m, n, NL), H (m, nheavy, NH);
   th (n - 1, 2): [t_k, h_k]; keep_at, heavy_at (n): position among the kept /
   heavy grid points, or -1 */
void {name}(const double* P, long m, long n, const double* th, double t_last,
            const long* keep_at, long nkeep, const long* heavy_at, long nheavy,
            double* X, double* F, double* Y, double* H) {{
  double p[NP * L], xa[NX * L], xb[NX * L], f[NX * L], t[2 * L], yl[NL * L], yh[NH * L];
  double *x = xa, *xn = xb, *swap;
  long b, k;
  int s, j, used;
  for (b = 0; b < m; b += L) {{
    used = m - b < L ? (int)(m - b) : L;
    for (s = 0; s < L; ++s) {{
      long src = b + (s < used ? s : used - 1);
      for (j = 0; j < NP; ++j) p[j * L + s] = P[src * NP + j];
    }}
    {{ const double* a[1] = {{p}}; double* r[1] = {{x}}; lane_x0(a, r); }}
    for (k = 0; k < n; ++k) {{
      for (s = 0; s < L; ++s) {{
        t[s] = k < n - 1 ? th[2 * k] : t_last;
        t[L + s] = k < n - 1 ? th[2 * k + 1] : 0.0;
      }}
      if (k < n - 1) {{
        const double* a[3] = {{x, t, p}}; double* r[2] = {{xn, f}}; lane_step(a, r);
      }} else {{
        const double* a[3] = {{t, x, p}}; double* r[1] = {{f}}; lane_rate(a, r);
      }}
      {{ const double* a[3] = {{t, x, p}}; double* r[1] = {{yl}}; lane_light(a, r); }}
      put(Y + (b * n + k) * NL, n * NL, yl, NL, used);
      if (keep_at[k] >= 0) {{
        put(X + (b * nkeep + keep_at[k]) * NX, nkeep * NX, x, NX, used);
        put(F + (b * nkeep + keep_at[k]) * NX, nkeep * NX, f, NX, used);
      }}
      if (heavy_at[k] >= 0) {{
        const double* a[3] = {{t, x, p}}; double* r[1] = {{yh}}; lane_heavy(a, r);
        put(H + (b * nheavy + heavy_at[k]) * NH, nheavy * NH, yh, NH, used);
      }}
      swap = x; x = xn; xn = swap;
    }}
  }}
}}
"""


def lane_functions(model: Model, light: Sequence[int], heavy: Sequence[int]
                   ) -> dict[str, ca.Function]:
    """The SX Functions of the trajectory, dense outputs (structural zeros made explicit)."""
    nx, n_p = model.f.size1_in(1), model.f.size1_in(2)
    t, x, p = ca.SX.sym("t"), ca.SX.sym("x", nx), ca.SX.sym("p", n_p)
    step = rk4_step(model)
    th = ca.SX.sym("th", 2)
    y = model.outputs(t, x, p)
    return {
        "x0": ca.Function("x0", [p], [ca.densify(model.x0(p))]),
        "step": ca.Function("step", [x, th, p], [ca.densify(o) for o in step(x, th, p)]),
        "rate": ca.Function("rate", [t, x, p], [ca.densify(model.f(t, x, p))]),
        "light": ca.Function("light", [t, x, p], [ca.densify(y[list(light)])]),
        "heavy": ca.Function("heavy", [t, x, p], [ca.densify(y[list(heavy)])]),
    }


def lane_sources(model: Model, light: Sequence[int], heavy: Sequence[int], opt: str,
                 compiler: Compiler) -> dict[str, tuple[str, str]]:
    """C sources (file -> (text, flags)) of the kernels and the driver."""
    funs = lane_functions(model, light, heavy)
    native = f"native: {native_target(compiler)}" if opt == NATIVE_OPT else "scalar build"
    driver = DRIVER.format(native=native, lanes=LANES, nx=model.f.size1_in(1),
                           n_p=model.f.size1_in(2), nl=len(light), nh=len(heavy),
                           name=DRIVER_NAME)
    out = {f"lane_{k}.c": (lane_kernel(funs[k], f"lane_{k}"), opt) for k in KERNELS}
    out["lane_driver.c"] = (driver, opt)
    return out


_long_p = ctypes.POINTER(ctypes.c_long)
_double_p = ctypes.POINTER(ctypes.c_double)


def _ptr(a: np.ndarray, kind: type = _double_p):  # noqa: ANN202 - a ctypes pointer
    return a.ctypes.data_as(kind)


@dataclass(frozen=True)
class LaneBatch:
    """:class:`~sepcasadi.runtime.batch_rk.RKBatch`'s interface on the lane kernels."""

    grid: np.ndarray
    heavy_at: np.ndarray
    keep: np.ndarray
    light: tuple[int, ...]
    heavy: tuple[int, ...]
    nx: int
    opt: str  # the flags it was built with (NATIVE_OPT, or the scalar fallback)
    library: str
    parallel: int = 1
    _lib: list = field(default_factory=list, repr=False, compare=False)

    @property
    def simd(self) -> bool:
        """Whether the native (vectorised) build is in use."""
        return self.opt == NATIVE_OPT

    def _fn(self):  # noqa: ANN202 - the loaded ctypes function
        if not self._lib:
            fn = getattr(ctypes.CDLL(self.library), DRIVER_NAME)
            fn.restype = None
            fn.argtypes = [_double_p, ctypes.c_long, ctypes.c_long, _double_p, ctypes.c_double,
                           _long_p, ctypes.c_long, _long_p, ctypes.c_long,
                           _double_p, _double_p, _double_p, _double_p]
            self._lib.append(fn)
        return self._lib[0]

    def run(self, P: np.ndarray) -> tuple[np.ndarray, ...]:
        """Samples ``P`` (m, n_p) -> X, F (m, len(keep), nx), L (m, nl, n), H (m, nh, n_heavy)."""
        P = np.ascontiguousarray(P, dtype=float)
        m, n, k, nh = len(P), len(self.grid), len(self.keep), len(self.heavy_at)
        X, F = np.empty((m, k, self.nx)), np.empty((m, k, self.nx))
        L, H = np.empty((m, n, len(self.light))), np.empty((m, nh, len(self.heavy)))
        th = np.ascontiguousarray(np.vstack([self.grid[:-1], np.diff(self.grid)]).T)
        keep_at, heavy_at = np.full(n, -1, dtype=np.int_), np.full(n, -1, dtype=np.int_)
        keep_at[self.keep], heavy_at[self.heavy_at] = np.arange(k), np.arange(nh)
        fn = self._fn()

        def part(a: int, b: int) -> None:
            if b > a:
                fn(_ptr(P[a:]), b - a, n, _ptr(th), float(self.grid[-1]), _ptr(keep_at, _long_p),
                   k, _ptr(heavy_at, _long_p), nh, _ptr(X[a:]), _ptr(F[a:]), _ptr(L[a:]),
                   _ptr(H[a:]))

        cuts = [LANES * int(np.ceil(m / LANES * i / self.parallel))
                for i in range(self.parallel + 1)]
        cuts = [min(c, m) for c in cuts]
        if self.parallel > 1:
            with ThreadPoolExecutor(self.parallel) as pool:
                list(pool.map(part, cuts[:-1], cuts[1:]))
        else:
            part(0, m)
        return X, F, L.transpose(0, 2, 1), H.transpose(0, 2, 1)


def lane_batch(model: Model, grid: np.ndarray, light: Sequence[int], heavy: Sequence[int],
               heavy_at: Sequence[int], keep: Sequence[int], parallel: int = 1,
               opt: str | None = None) -> LaneBatch:
    """Build and compile (cached) a :class:`LaneBatch`.

    ``opt``: the flags (default :func:`~sepcasadi.runtime.simd.native_opt`:
    the native build if the compiler takes its flags, else the scalar one).

    Raises
    ------
    CompileError
        No compiler, compiling failed, or a Function has a form the lane
        rewriter does not know.
    """
    if len(grid) < 2:
        raise CompileError("lane batch: the grid needs two points")
    compiler = require_compiler()
    opt = native_opt(compiler) if opt is None else opt
    lib, _ = cached_library(compiler, "lane_traj",
                            lane_sources(model, light, heavy, opt, compiler))
    return LaneBatch(np.asarray(grid, dtype=float), np.asarray(heavy_at, dtype=int),
                     np.asarray(keep, dtype=int), tuple(light), tuple(heavy),
                     model.f.size1_in(1), opt, str(lib), max(1, parallel))
