"""Dispersed trajectories, fast: only the outputs the hazard metric reads, compiled when possible.

A :class:`BatchRunner` is built once per process and turns a parameter
vector into the :class:`~sepcasadi.runtime.hazard.HazardMetric` of its
trajectory. What it saves against ``simulate`` + ``hazard_metric``:

- outputs: only the rows the metric reads (each strap-on's clearance to the
  core, its parts code, stroke left and clear margin, its clearances to the
  other strap-ons and its plume clearance), not the model's ~65 rows, on the
  output grid by one mapped call; the other rows of the trajectory are NaN
  and nothing reads them;
- the refinement's calls (about a hundred per trajectory) through
  ``Function.call`` (:class:`_Call`, 5 times cheaper than ``__call__``);
- backend ``compiled``: the time-scaled DAE and those rows as compiled C
  (:func:`~sepcasadi.runtime.compiled.compiled_backend`, cached on disk, so
  Dask workers load it, they do not build it); the metric's refinement
  between output times (Hermite states, golden section, regula falsi, about
  a hundred evaluations of the rows per trajectory) then calls the compiled
  rows and right-hand side too;
- tolerance: :data:`BATCH_SETTINGS` (Adams, functional iteration,
  rtol = atol = 1e-8) instead of the problem's. Its effect on each sample's
  clearance is measured, not assumed: the study re-runs a subset with the
  problem's settings through ``simulate`` and reports the largest difference
  (``accuracy_check`` in summary.json; measured: under 1 mm except where
  a strap-on is deep inside the core and the 5 ms refinement it shares
  with ``simulate`` finds a second local minimum, 3.4 mm off on 1 sample of
  240, see :mod:`~sepcasadi.studies.monte_carlo_check`).

Long runs use the chunk backend ``rk4`` instead
(:mod:`~sepcasadi.studies.monte_carlo_fast`, ~4x faster); this runner is
its fallback for the samples it cannot take.

Backend ``vm`` is the same on CasADi's virtual machine (when there is no
compiler); ``auto`` takes ``compiled`` when a compiler is found.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from sepcasadi import names
from sepcasadi.errors import CompileError, IntegrationError
from sepcasadi.model.model import Model
from sepcasadi.problem.schema import Simulation
from sepcasadi.runtime.compiled import compiled_backend, output_rows_function
from sepcasadi.runtime.compiler import find_compiler
from sepcasadi.runtime.hazard import HazardEvaluator, HazardMetric, hazard_metric
from sepcasadi.runtime.hermite import BetweenSamples
from sepcasadi.runtime.settings import IntegratorSettings
from sepcasadi.runtime.simulate import (
    Trajectory,
    integrate_states,
    make_integrator,
    output_grid,
)

#: The batch path's integrator settings (see module; measured per run).
BATCH_SETTINGS = IntegratorSettings(rtol=1e-8, atol=1e-8)
BACKENDS = ("auto", "compiled", "vm", "rk4")  # rk4: studies.monte_carlo_fast
#: ``auto`` compiles from this many samples on: the first compile of the rk4
#: backend takes ~20 s, of its CVODES fallback 1-1.5 min (then cached); the
#: rk4 rate (~5-10x the compiled CVODES batch's, benchmarks/README.md) wins
#: that back after a few thousand samples. Once compiled (cached), ``auto``
#: takes rk4 at any n (:mod:`~sepcasadi.studies.monte_carlo_kernels`).
AUTO_COMPILE_N = 2000


def metric_rows(model: Model, hazard_rows: tuple[int, ...]) -> tuple[int, ...]:
    """``hazard_rows`` first, then the other rows the hazard metric reads.

    Those are every clearance (to the core and between strap-ons) and each
    strap-on's plume clearance.
    """
    tab, extra = model.output_table, []
    plumes = {names.output(s, "clearance_plume") for s in model.strapon_names}
    for key in tab.names:
        try:
            is_clearance = names.parse(key).quantity == names.CLEARANCE
        except ValueError:
            is_clearance = False
        if is_clearance or key in plumes:
            extra.append(tab.index(key))
    return tuple(hazard_rows) + tuple(r for r in extra if r not in hazard_rows)


class _Call:
    """A Function called through ``Function.call`` on a list of DMs.

    Measured on the paper's rows: 18 us a call against ~100 us through
    ``Function.__call__``'s argument dispatch (the refinement makes about a
    hundred calls per trajectory). The parameter vector, the same for every
    call of a trajectory, is converted once.
    """

    def __init__(self, fun: ca.Function, scale: float | None = None) -> None:
        self.fun, self.scale = fun, scale  # scale: t_end of a time-scaled DAE
        self._p: tuple[np.ndarray, ca.DM] | None = None

    def _pdm(self, p: np.ndarray) -> ca.DM:
        # Keyed by the array itself, held here: an id() could be reused by the next
        # trajectory's array once this one is freed (it was, on the Dask workers).
        if self._p is None or self._p[0] is not p:
            pdm = ca.DM(p)
            self._p = (p, pdm if self.scale is None else ca.vertcat(pdm, self.scale))
        return self._p[1]

    def __call__(self, t: float, x: np.ndarray, p: np.ndarray) -> np.ndarray:
        x_dm = ca.DM(np.reshape(x, (-1, 1)))  # a column converts 1.6x faster than a 1-D array
        if self.scale is None:
            return self.fun.call([ca.DM(t), x_dm, self._pdm(p)])[0].full()
        empty = ca.DM(0, 1)
        out = self.fun.call([ca.DM(t / self.scale), x_dm, empty, self._pdm(p), empty])[0]
        return out.full() / self.scale


class FastRows:
    """The hazard rows and the model's rate ``f(t, x, p)``, called through :class:`_Call`.

    Duck-types :class:`~sepcasadi.runtime.hermite.OutputRows` (``rows``,
    ``function``, ``f``, ``on``) for the metric's refinement between output
    times; ``rate_scale``: the rate comes from the time-scaled DAE of the
    compiled backend, ``t_end`` its time scale.
    """

    def __init__(self, rows: tuple[int, ...], function: ca.Function, rate: ca.Function,
                 rate_scale: float | None = None) -> None:
        self.rows = rows
        self.function = _Call(function)
        self.f = _Call(rate, rate_scale)

    def on(self, traj: Trajectory) -> BetweenSamples:
        """These rows between the output times of ``traj``."""
        return BetweenSamples(self, traj)  # type: ignore[arg-type]


def _stacked(parts: list[ca.Function], n: int, nx: int, n_p: int) -> ca.Function:
    """``(t (1, n), X, p) -> vertcat`` of the mapped ``parts``."""
    t, x, p = ca.MX.sym("t", 1, n), ca.MX.sym("x", nx, n), ca.MX.sym("p", n_p)
    return ca.Function("metric_rows", [t, x, p], [ca.vertcat(*[f.map(n)(t, x, p) for f in parts])])


@dataclass(frozen=True)
class BatchRunner:
    """Parameters -> hazard metric of one process (see module)."""

    model: Model
    grid: np.ndarray
    rows: tuple[int, ...]
    integrator: ca.Function
    outputs: ca.Function  # (t (1, n), X (nx, n), p) -> Y (len(rows), n)
    hazard: HazardEvaluator
    backend: str
    settings: IntegratorSettings
    scaled: bool  # the integrator's parameter is [p, t_final] (compiled)

    def trajectory(self, p: np.ndarray) -> Trajectory:
        """States on the grid and the metric's rows (others NaN); IntegrationError on failure."""
        X = integrate_states(self.model, self.integrator, p, self.settings.plugin,
                             float(self.grid[-1]) if self.scaled else None)
        Y = np.full((len(self.grid), len(self.model.output_table.names)), np.nan)
        Y[:, list(self.rows)] = np.array(self.outputs(self.grid[None, :], X, ca.DM(p))).T
        return Trajectory(self.model, np.asarray(p, dtype=float).copy(), self.grid, X.T, Y)

    def metric(self, p: np.ndarray) -> HazardMetric:
        """The hazard metric at ``p``; IntegrationError if the integration fails."""
        return hazard_metric(self.trajectory(p), self.hazard)


def resolve_backend(backend: str, n: int | None = None, cached: bool = False) -> str:
    """``auto`` -> ``rk4`` (:mod:`~sepcasadi.studies.monte_carlo_fast`) if a compiler
    is found and either its kernels are ``cached`` (compiled before: no compile to
    win back, any ``n``) or ``n`` (None: any) is at least :data:`AUTO_COMPILE_N`;
    else ``vm``."""
    if backend not in BACKENDS:
        raise ValueError(f"backend must be one of {BACKENDS}, not {backend!r}")
    if backend == "auto":
        big = cached or n is None or n >= AUTO_COMPILE_N
        return "rk4" if big and find_compiler() is not None else "vm"
    return backend


def batch_runner(model: Model, sim: Simulation, backend: str = "auto",
                 settings: IntegratorSettings = BATCH_SETTINGS) -> BatchRunner:
    """Build the runner once (compiles or loads the C for ``compiled``).

    Raises
    ------
    IntegrationError
        ``compiled`` asked for and no compiler, or compiling failed.
    """
    grid = output_grid(sim)
    n = len(grid)
    plain = HazardEvaluator.of(model, n)
    rows = metric_rows(model, plain.rows.rows)
    chosen = resolve_backend(backend)
    chosen = "compiled" if chosen == "rk4" else chosen  # this runner's own compiled path
    if chosen == "vm":
        integ = make_integrator(model, sim.model_copy(update={"compiled": False}), grid, settings)
        fast_vm = FastRows(plain.rows.rows, plain.rows.function, model.f)
        return BatchRunner(model, grid, rows, integ, output_rows_function(model, rows).map(n),
                           HazardEvaluator(plain.grid, fast_vm, plain.layout),  # type: ignore
                           "vm", settings, False)
    hazard_rows = tuple(plain.rows.rows)
    extra = rows[len(hazard_rows):]
    try:
        lib = compiled_backend(model, hazard_rows)
        libs = [lib.outputs] + ([compiled_backend(model, extra).outputs] if extra else [])
    except CompileError as exc:
        raise IntegrationError(f"Monte Carlo, compiled backend: {exc}") from None
    t_end = float(grid[-1])
    interval = t_end / max(1, n - 1)
    integ = ca.integrator("mc", settings.plugin, lib.dae, 0.0, list(grid[1:] / t_end),
                          settings.options(interval))
    nx, n_p = model.f.size1_in(1), model.f.size1_in(2)
    fast = FastRows(hazard_rows, lib.outputs, lib.dae, t_end)
    hazard = HazardEvaluator(plain.grid, fast, plain.layout)  # type: ignore[arg-type]
    return BatchRunner(model, grid, rows, integ, _stacked(libs, n, nx, n_p), hazard, "compiled",
                       settings, True)
