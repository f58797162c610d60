"""Dormand-Prince 5(4) in generated C: ``simulate``'s integration without CVODES' overhead.

CVODES (Adams, functional iteration) on the compiled right-hand side spends
most of its time outside the model on the paper problem: 786 right-hand
sides of about 0.6 us each in 1.7 ms. This module writes an explicit
Dormand-Prince 5(4) integrator in C around the same right-hand side (the
same expression graph as :func:`~sepcasadi.runtime.compiled.dae_function`,
common subexpressions merged), compiles it once (cached like the other
libraries) and loads it with :func:`casadi.external` as a Function
``(x0, p) -> xf`` on the output grid, the integrator's own signature.

The algorithm is scipy's ``RK45`` step for step: the same tableau, the same
initial step (``select_initial_step``), the same step-size controller
(safety 0.9, factors 0.2-10, no growth after a rejection, RMS error norm
with ``atol + max(|y|, |y_new|) rtol``) and the same quartic dense output
at the output times. So at a tolerance it takes the steps scipy takes
(``tests/physics/test_dopri5.py``: the same number of right-hand sides and
the same states to 1e-9 m), and its accuracy is the baseline's.

The C has no state outside the work memory CasADi passes to it, so
Functions of one library can run in several threads at once. It returns
1 when the step falls below ten units in the last place of ``t``
(scipy's ``TOO_SMALL_STEP``; non-finite states end there too) and 2
after ``max_num_steps`` attempted steps; CasADi then raises RuntimeError.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from sepcasadi.errors import CompileError
from sepcasadi.model.model import Model
from sepcasadi.runtime.compiled import require_compiler
from sepcasadi.runtime.compiler import FAST_OPT, cached_library

RHS_NAME = "sepcasadi_rk_rhs"
DOPRI5_NAME = "sepcasadi_dopri5"

#: Dormand-Prince 5(4) with scipy's RK45 coefficients (C, A, B, E and dense-output P)
_TABLEAU = r"""
static const casadi_real rk_c[6] = {0.0, 1.0/5, 3.0/10, 4.0/5, 8.0/9, 1.0};
static const casadi_real rk_a[6][5] = {
  {0, 0, 0, 0, 0},
  {1.0/5, 0, 0, 0, 0},
  {3.0/40, 9.0/40, 0, 0, 0},
  {44.0/45, -56.0/15, 32.0/9, 0, 0},
  {19372.0/6561, -25360.0/2187, 64448.0/6561, -212.0/729, 0},
  {9017.0/3168, -355.0/33, 46732.0/5247, 49.0/176, -5103.0/18656}};
static const casadi_real rk_b[6] = {35.0/384, 0, 500.0/1113, 125.0/192, -2187.0/6784, 11.0/84};
static const casadi_real rk_e[7] = {-71.0/57600, 0, 71.0/16695, -71.0/1920, 17253.0/339200,
                                    -22.0/525, 1.0/40};
static const casadi_real rk_p[7][4] = {
  {1, -8048581381.0/2820520608, 8663915743.0/2820520608, -12715105075.0/11282082432},
  {0, 0, 0, 0},
  {0, 131558114200.0/32700410799, -68118460800.0/10900136933, 87487479700.0/32700410799},
  {0, -1754552775.0/470086768, 14199869525.0/1410260304, -10690763975.0/1880347072},
  {0, 127303824393.0/49829197408, -318862633887.0/49829197408,
   701980252875.0/199316789632},
  {0, -282668133.0/205662961, 2019193451.0/616988883, -1453857185.0/822651844},
  {0, 40617522.0/29380423, -110615467.0/29380423, 69997945.0/29380423}};
"""

_DRIVER = r"""
/* f(t, x, p) into f; arg, res, iw, w: the right-hand side's work memory */
static int rk_rhs(casadi_real t, const casadi_real* x, const casadi_real* p, casadi_real* f,
                  const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w) {
  casadi_real tt = t;
  arg[0] = &tt; arg[1] = x; arg[2] = p; res[0] = f;
  return RHS_NAME(arg, res, iw, w, 0);
}

/* one right-hand side, counted; nonzero return on failure */
#define RK_F(T, X, F) (++n_rhs, rk_rhs(T, X, p, F, ra, rr, iw, rw))

static casadi_real rk_rms(const casadi_real* v) {
  casadi_real s = 0;
  casadi_int i;
  for (i = 0; i < RK_NX; ++i) s += v[i] * v[i];
  return sqrt(s) / sqrt((casadi_real) RK_NX);
}

/* (x0[nx], p[np], tout[nout], opt[4] = (t0, rtol, atol, max_num_steps))
   -> (xf[nx, nout], counts[2] = (right-hand sides, attempted steps)) */
CASADI_SYMBOL_EXPORT int DOPRI5_NAME(const casadi_real** arg, casadi_real** res,
                                     casadi_int* iw, casadi_real* w, int mem) {
  const casadi_real *x0 = arg[0], *p = arg[1], *tout = arg[2], *opt = arg[3];
  casadi_real *xf = res[0], *count = res[1];
  const casadi_real** ra = arg + 4;
  casadi_real** rr = res + 2;
  casadi_real *K = w, *y = K + 7 * RK_NX, *yn = y + RK_NX, *tmp = yn + RK_NX;
  casadi_real *pz = tmp + RK_NX, *rw = pz + RK_NP;
  casadi_real t, t_bound, rtol, atol, h, h_abs, tn, d0, d1, d2, h0, h1, en, factor;
  casadi_int i, j, s, k = 0, n_steps = 0, n_rhs = 0, max_steps;
  int accepted, rejected;
  (void) mem;
  if (!tout || !opt) return 3;
  t = opt[0]; rtol = opt[1]; atol = opt[2]; max_steps = (casadi_int) opt[3];
  t_bound = tout[RK_NOUT - 1];
  for (i = 0; i < RK_NP; ++i) pz[i] = 0;
  if (!p) p = pz;
  for (i = 0; i < RK_NX; ++i) y[i] = x0 ? x0[i] : 0;
  if (RK_F(t, y, K)) return 3;
  /* scipy select_initial_step, error estimator order 4 */
  for (i = 0; i < RK_NX; ++i) {
    casadi_real sc = atol + fabs(y[i]) * rtol;
    tmp[i] = y[i] / sc; yn[i] = K[i] / sc;
  }
  d0 = rk_rms(tmp); d1 = rk_rms(yn);
  h0 = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
  if (h0 > t_bound - t) h0 = t_bound - t;
  for (i = 0; i < RK_NX; ++i) tmp[i] = y[i] + h0 * K[i];
  if (RK_F(t + h0, tmp, yn)) return 3;
  for (i = 0; i < RK_NX; ++i) tmp[i] = (yn[i] - K[i]) / (atol + fabs(y[i]) * rtol);
  d2 = rk_rms(tmp) / h0;
  h1 = (d1 <= 1e-15 && d2 <= 1e-15) ? fmax(1e-6, h0 * 1e-3)
                                      : pow(0.01 / fmax(d1, d2), 1.0 / 5);
  h_abs = 100 * h0;
  if (h1 < h_abs) h_abs = h1;
  if (t_bound - t < h_abs) h_abs = t_bound - t;
  while (k < RK_NOUT && tout[k] <= t) {  /* output times at t0 */
    if (xf) for (i = 0; i < RK_NX; ++i) xf[k * RK_NX + i] = y[i];
    ++k;
  }
  while (t < t_bound) {
    casadi_real min_step = 10 * fabs(nextafter(t, INFINITY) - t);
    if (h_abs < min_step) h_abs = min_step;
    accepted = 0; rejected = 0;
    while (!accepted) {
      if (!(h_abs >= min_step)) return 1;  /* scipy's h_abs < min_step; NaN fails at once */
      if (++n_steps > max_steps) return 2;
      tn = t + h_abs;
      if (tn - t_bound > 0) tn = t_bound;
      h = tn - t; h_abs = fabs(h);
      for (s = 1; s < 6; ++s) {
        for (i = 0; i < RK_NX; ++i) {
          casadi_real dy = 0;
          for (j = 0; j < s; ++j) dy += K[j * RK_NX + i] * rk_a[s][j];
          tmp[i] = y[i] + dy * h;
        }
        if (RK_F(t + rk_c[s] * h, tmp, K + s * RK_NX)) return 3;
      }
      for (i = 0; i < RK_NX; ++i) {
        casadi_real dy = 0;
        for (j = 0; j < 6; ++j) dy += K[j * RK_NX + i] * rk_b[j];
        yn[i] = y[i] + h * dy;
      }
      if (RK_F(t + h, yn, K + 6 * RK_NX)) return 3;
      for (i = 0; i < RK_NX; ++i) {
        casadi_real e = 0, sc = atol + fmax(fabs(y[i]), fabs(yn[i])) * rtol;
        for (j = 0; j < 7; ++j) e += K[j * RK_NX + i] * rk_e[j];
        tmp[i] = e * h / sc;
      }
      en = rk_rms(tmp);
      if (en < 1) {
        factor = en == 0 ? 10.0 : fmin(10.0, 0.9 * pow(en, -1.0 / 5));
        if (rejected && factor > 1) factor = 1;
        h_abs *= factor;
        accepted = 1;
      } else {
        factor = 0.9 * pow(en, -1.0 / 5);
        h_abs *= (factor > 0.2) ? factor : 0.2;  /* NaN: 0.2, as Python's max */
        rejected = 1;
      }
    }
    while (k < RK_NOUT && tout[k] <= tn) {  /* quartic dense output on (t, tn] */
      casadi_real x = (tout[k] - t) / h, pw[4];
      pw[0] = x; pw[1] = x * x; pw[2] = pw[1] * x; pw[3] = pw[2] * x;
      if (xf) for (i = 0; i < RK_NX; ++i) {
        casadi_real q = 0;
        for (s = 0; s < 4; ++s) {
          casadi_real qs = 0;
          for (j = 0; j < 7; ++j) qs += K[j * RK_NX + i] * rk_p[j][s];
          q += qs * pw[s];
        }
        xf[k * RK_NX + i] = h * q + y[i];
      }
      ++k;
    }
    for (i = 0; i < RK_NX; ++i) { y[i] = yn[i]; K[i] = K[6 * RK_NX + i]; }
    t = tn;
  }
  if (count) { count[0] = (casadi_real) n_rhs; count[1] = (casadi_real) n_steps; }
  for (i = 0; i < RK_NX * RK_NOUT; ++i) if (xf && xf[i] != xf[i]) return 1;
  return 0;
}

static const casadi_int rk_s_x0[3] = {RK_NX, 1, 1};
static const casadi_int rk_s_p[3] = {RK_NP, 1, 1};
static const casadi_int rk_s_t[3] = {RK_NOUT, 1, 1};
static const casadi_int rk_s_opt[3] = {4, 1, 1};
static const casadi_int rk_s_xf[3] = {RK_NX, RK_NOUT, 1};
static const casadi_int rk_s_count[3] = {2, 1, 1};

CASADI_SYMBOL_EXPORT casadi_int DOPRI5_NAME_n_in(void) { return 4; }
CASADI_SYMBOL_EXPORT casadi_int DOPRI5_NAME_n_out(void) { return 2; }
CASADI_SYMBOL_EXPORT const char* DOPRI5_NAME_name_in(casadi_int i) {
  switch (i) {
    case 0: return "x0"; case 1: return "p"; case 2: return "tout"; case 3: return "opt";
    default: return 0;
  }
}
CASADI_SYMBOL_EXPORT const char* DOPRI5_NAME_name_out(casadi_int i) {
  return i == 0 ? "xf" : i == 1 ? "counts" : 0;
}
CASADI_SYMBOL_EXPORT const casadi_int* DOPRI5_NAME_sparsity_in(casadi_int i) {
  switch (i) {
    case 0: return rk_s_x0; case 1: return rk_s_p; case 2: return rk_s_t;
    case 3: return rk_s_opt; default: return 0;
  }
}
CASADI_SYMBOL_EXPORT const casadi_int* DOPRI5_NAME_sparsity_out(casadi_int i) {
  return i == 0 ? rk_s_xf : i == 1 ? rk_s_count : 0;
}
CASADI_SYMBOL_EXPORT int DOPRI5_NAME_work(casadi_int *sz_arg, casadi_int* sz_res,
                                          casadi_int *sz_iw, casadi_int *sz_w) {
  casadi_int rk_rhs_sz_arg = 0, rk_rhs_sz_res = 0, rk_rhs_sz_iw = 0, rk_rhs_sz_w = 0;
  RHS_NAME_work(&rk_rhs_sz_arg, &rk_rhs_sz_res, &rk_rhs_sz_iw, &rk_rhs_sz_w);
  if (sz_arg) *sz_arg = 4 + (rk_rhs_sz_arg > 3 ? rk_rhs_sz_arg : 3);
  if (sz_res) *sz_res = 2 + (rk_rhs_sz_res > 1 ? rk_rhs_sz_res : 1);
  if (sz_iw) *sz_iw = rk_rhs_sz_iw;
  if (sz_w) *sz_w = 10 * RK_NX + RK_NP + rk_rhs_sz_w;
  return 0;
}
"""


def rhs_function(model: Model) -> ca.Function:
    """``(t, x, p) -> f``: the model's right-hand side, common subexpressions merged.

    The same expression graph as the ``ode`` of
    :func:`~sepcasadi.runtime.compiled.dae_function` (what CVODES integrates).
    """
    nx, n_p = model.f.size1_in(1), model.f.size1_in(2)
    t, x, p = ca.SX.sym("t"), ca.SX.sym("x", nx), ca.SX.sym("p", n_p)
    return ca.Function(RHS_NAME, [t, x, p], [ca.cse(model.f(t, x, p))], ["t", "x", "p"], ["f"])


def dopri5_source(model: Model, n_out: int) -> str:
    """C of the integrator for ``n_out`` output times (the right-hand side included)."""
    gen = ca.CodeGenerator("dopri5.c")
    gen.add(rhs_function(model))
    nx, n_p = model.f.size1_in(1), model.f.size1_in(2)
    driver = _DRIVER.replace("RHS_NAME", RHS_NAME).replace("DOPRI5_NAME", DOPRI5_NAME)
    return (f"{gen.dump()}\n#define RK_NX {nx}\n#define RK_NP {n_p}\n#define RK_NOUT {n_out}\n"
            f"{_TABLEAU}{driver}")


def compiled_dopri5(model: Model, grid: np.ndarray, rtol: float, atol: float,
                    max_num_steps: int) -> ca.Function:
    """The integrator ``(x0, p) -> (xf, counts)`` on ``grid[1:]`` from ``grid[0]``, compiled C.

    ``counts``: right-hand sides evaluated and steps attempted (rejected
    ones included); ``xf`` (nx, n - 1) as CasADi's integrators.

    The library is compiled once per model structure and number of output
    times (cached); the grid and the settings are inputs of the C function.

    Raises
    ------
    CompileError
        No compiler, or compiling failed.
    """
    grid = np.asarray(grid, dtype=float)
    if grid.ndim != 1 or len(grid) < 2 or np.any(np.diff(grid) <= 0):
        raise CompileError("the output grid must be increasing with at least two times")
    lib, _ = cached_library(require_compiler(), "dopri5",
                            {"dopri5.c": (dopri5_source(model, len(grid) - 1), FAST_OPT)})
    ext = ca.external(DOPRI5_NAME, str(lib))
    nx, n_p = model.f.size1_in(1), model.f.size1_in(2)
    x0, p = ca.MX.sym("x0", nx), ca.MX.sym("p", n_p)
    opt = ca.DM([float(grid[0]), float(rtol), float(atol), float(max_num_steps)])
    xf, counts = ext(x0, p, ca.DM(grid[1:]), opt)
    return ca.Function("F", [x0, p], [xf, counts], ["x0", "p"], ["xf", "counts"])
