"""Numeric runs of the model through CasADi integrators."""

from __future__ import annotations

import threading
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from sepcasadi import names
from sepcasadi.errors import CompileError, IntegrationError
from sepcasadi.model.model import Model
from sepcasadi.problem.schema import Simulation
from sepcasadi.runtime.compiled import compiled_dae, compiled_output_map, dae_function
from sepcasadi.runtime.dopri5 import compiled_dopri5
from sepcasadi.runtime.settings import DOPRI5, IntegratorSettings, use_compiled


@dataclass(frozen=True)
class Trajectory:
    """Immutable time histories of states and outputs, named and unit-labelled.

    ``t`` [s] has shape (n,); ``x`` (n, nx) and ``y`` (n, ny) follow the
    model's state and output tables.
    """

    model: Model
    p: np.ndarray
    t: np.ndarray
    x: np.ndarray
    y: np.ndarray

    def __post_init__(self) -> None:
        for arr in (self.p, self.t, self.x, self.y):
            arr.setflags(write=False)

    def __getitem__(self, name: str) -> np.ndarray:
        """Time history of a state or output by name."""
        if name in self.model.output_table.names:
            return self.y[:, self.model.output_table.index(name)]
        return self.x[:, self.model.states.index(name)]

    def unit(self, name: str) -> str:
        """Unit of a state or output."""
        tab = self.model.output_table
        if name in tab.names:
            return tab.units[tab.index(name)]
        return self.model.states.units[self.model.states.index(name)]

    def min_clearance(self, strapon: str) -> tuple[float, float]:
        """Minimum over the output grid of the strap-on's clearance [m] and its time [s]."""
        c = self[names.clearance(strapon)]
        k = int(np.argmin(c))
        return float(c[k]), float(self.t[k])


def output_grid(sim: Simulation) -> np.ndarray:
    """Output times [s], t = 0 included."""
    return np.linspace(0.0, sim.t_final, sim.n_output)


def make_integrator(model: Model, sim: Simulation, grid: np.ndarray | None = None,
                    settings: IntegratorSettings | None = None,
                    **extra: object) -> ca.Function:
    """CasADi integrator ``(x0, p) -> xf`` on the output grid (t = 0 excluded).

    ``settings`` default to the problem's (:meth:`IntegratorSettings.of`);
    ``extra`` are further CasADi options. With ``sim.compiled`` true, or
    "auto" (the default) and a C compiler found, the right-hand side and
    the derivatives the integrator uses are generated C, compiled once and
    cached on disk (:mod:`sepcasadi.runtime.compiled`; about 6 s the first
    time for the paper model); states and first-order sensitivities are the
    same as without. Raises IntegrationError if ``compiled: true`` and there
    is no compiler, or compiling fails ("auto" falls back to the VM).

    ``integrator: dopri5`` (and no ``settings`` or ``extra`` given): the
    Dormand-Prince 5(4) of :mod:`sepcasadi.runtime.dopri5` in compiled C,
    values only (no sensitivities); on the VM ("auto" without a compiler,
    or ``compiled: false``) CVODES Adams at the same tolerances.
    """
    grid = output_grid(sim) if grid is None else grid
    if settings is None and sim.integrator == DOPRI5 and not extra and use_compiled(sim.compiled):
        try:
            return compiled_dopri5(model, grid, sim.rtol, sim.atol,
                                   IntegratorSettings().max_num_steps)
        except CompileError as exc:
            if sim.compiled is True:
                raise IntegrationError(f"simulation.compiled: {exc}") from None
    settings = IntegratorSettings.of(sim) if settings is None else settings
    if use_compiled(sim.compiled):
        try:
            dae = compiled_dae(model)
        except CompileError as exc:
            if sim.compiled is True:
                raise IntegrationError(f"simulation.compiled: {exc}") from None
            dae = dae_function(model)
    else:
        dae = dae_function(model)
    interval = float(grid[-1] - grid[0]) / max(1, len(grid) - 1)
    opts = {**settings.options(interval), **extra}
    return ca.integrator("F", settings.plugin, dae, float(grid[0]), list(grid[1:]), opts)


def output_map(model: Model, sim: Simulation, n: int | None = None) -> ca.Function:
    """Every output at the ``n`` (default ``sim.n_output``) grid times in one call.

    ``(t (1, n), X (nx, n), p) -> Y (ny, n)``. On compiled C
    (:func:`~sepcasadi.runtime.compiled.compiled_output_map`, values only, cached on
    disk) when ``simulation.compiled`` resolves to true, else the model's
    outputs mapped on CasADi's VM; the two agree to the last bit (the C is
    compiled without fused multiply-adds). ``compiled: "auto"`` falls back to
    the VM if compiling fails; ``compiled: true`` raises IntegrationError.
    """
    n = sim.n_output if n is None else n
    if use_compiled(sim.compiled):
        try:
            return compiled_output_map(model, n)
        except CompileError as exc:
            if sim.compiled is True:
                raise IntegrationError(f"simulation.compiled: {exc}") from None
    return model.outputs.map("outputs_on_grid", "serial", n, [2], [])


def simulate(model: Model, p: np.ndarray, sim: Simulation,
             integrator: ca.Function | None = None,
             settings: IntegratorSettings | None = None,
             outputs: ca.Function | None = None) -> Trajectory:
    """Integrate from the model's initial state at parameters ``p``.

    ``integrator`` (from :func:`make_integrator`) and ``outputs`` (from
    :func:`output_map`, or any Function ``(t (1, n), X (nx, n), p) -> Y (ny, n)``)
    are reused if given, else built (``settings`` default to the problem's).
    Building costs tens of milliseconds even on a cache hit (the compiled
    libraries are looked up and verified): in a loop, pass both, or use
    :func:`make_simulator`.

    Raises
    ------
    IntegrationError
        The integrator failed (the attitude has no singular value: a body may
        tumble through any angle).
    """
    grid = output_grid(sim)
    integ = make_integrator(model, sim, grid, settings) if integrator is None else integrator
    outs = output_map(model, sim, len(grid)) if outputs is None else outputs
    return Simulator(model, sim, integ, outs, _Buffers(model, integ, outs, grid))(p)


def _failure(plugin: str, exc: Exception) -> IntegrationError:
    return IntegrationError(f"integrator {plugin} failed: {str(exc).splitlines()[-1]}")


def integrate_states(model: Model, integrator: ca.Function, p: np.ndarray, plugin: str,
                     t_end: float | None = None) -> np.ndarray:
    """States on the output grid, x(0) first, as columns (nx, n).

    ``t_end`` given: the integrator is the time-scaled DAE, its parameter
    ``[p, t_end]``. Raises IntegrationError naming ``plugin`` if the
    integrator fails or returns non-finite states.
    """
    p_dm = ca.DM(p)
    x0 = model.x0(p_dm)
    try:
        xf = integrator(x0=x0, p=p_dm if t_end is None else ca.vertcat(p_dm, t_end))["xf"]
    except RuntimeError as exc:
        raise _failure(plugin, exc) from None
    X = np.hstack([np.array(x0), np.array(xf)])
    if not np.all(np.isfinite(X)):
        raise IntegrationError("integrator returned non-finite states")
    return X


def _run(model: Model, sim: Simulation, integrator: ca.Function, outputs: ca.Function,
         p: np.ndarray) -> Trajectory:
    """Integrate from ``x0(p)`` and evaluate the mapped ``outputs`` on the output grid."""
    grid = output_grid(sim)
    X = integrate_states(model, integrator, p, sim.integrator)
    Y = np.array(outputs(grid, X, ca.DM(p))).T
    return Trajectory(model, np.asarray(p, dtype=float).copy(), grid, X.T, Y)


class _Buffers:
    """Memory the three Functions of a run read and write in place (no conversions).

    CasADi's conversions between numpy and DM cost ~1.7 ms a run on the
    paper problem (about 40 ns an entry) against 4.5 ms of computing: with
    :meth:`casadi.Function.buffer` ``x0(p)`` writes the first row of ``X``,
    the integrator the others (its ``xf``, column-major (nx, n - 1), is
    row-major (n - 1, nx)) and the outputs read ``X`` and write ``Y``
    (n, ny) in the same way. Not re-entrant: one run at a time.
    """

    def __init__(self, model: Model, integrator: ca.Function, outputs: ca.Function,
                 grid: np.ndarray) -> None:
        n, nx = len(grid), model.f.size1_in(1)
        sizes = {"the integrator's xf": (integrator.nnz_out(integrator.index_out("xf")),
                                         (n - 1) * nx),
                 "the outputs' X": (outputs.nnz_in(1), n * nx)}
        for what, (got, want) in sizes.items():
            if got != want:  # a buffer of another size would be read or written in part
                raise ValueError(f"{what} has {got} entries, the output grid needs {want}")
        self._lock = threading.Lock()
        self.t = np.ascontiguousarray(grid, dtype=float)
        self.p = np.zeros(model.f.size1_in(2))
        self.X = np.zeros((n, nx))
        self.Y = np.zeros((n, outputs.size1_out(0)))
        self._x0 = self._bind(model.x0, {0: self.p}, {0: self.X[0]})
        self._integ = self._bind(integrator, {integrator.index_in("x0"): self.X[0],
                                              integrator.index_in("p"): self.p},
                                 {integrator.index_out("xf"): self.X[1:]})
        self._outputs = self._bind(outputs, {0: self.t, 1: self.X, 2: self.p}, {0: self.Y})

    @staticmethod
    def _bind(fun: ca.Function, args: dict, results: dict) -> tuple:
        buf, evaluate = fun.buffer()
        for i, a in args.items():
            buf.set_arg(i, memoryview(a))
        for i, r in results.items():
            buf.set_res(i, memoryview(r))
        return buf, evaluate

    @staticmethod
    def _eval(pair: tuple, what: str) -> None:
        buf, evaluate = pair
        evaluate()
        if buf.ret() != 0:
            raise RuntimeError(f"{what} returned {buf.ret()}")

    def run(self, p: np.ndarray, plugin: str) -> tuple[np.ndarray, np.ndarray]:
        """States (n, nx) and outputs (n, ny) at ``p``, fresh arrays (IntegrationError).

        Raises ValueError for a ``p`` of another shape (it would broadcast) and
        RuntimeError when called again before a run ends (from another thread).
        """
        if np.shape(p) != self.p.shape:
            raise ValueError(f"p has shape {np.shape(p)}; the model has {self.p.size} parameters")
        if not self._lock.acquire(blocking=False):
            raise RuntimeError("a Simulator was called from two threads at once; use one per "
                               "thread")
        try:
            self.p[:] = p
            self._eval(self._x0, "x0")
            try:
                self._eval(self._integ, "the integrator")
            except RuntimeError as exc:
                raise _failure(plugin, exc) from None
            if not np.all(np.isfinite(self.X)):
                raise IntegrationError("integrator returned non-finite states")
            self._eval(self._outputs, "the outputs")
            return self.X.copy(), self.Y.copy()
        finally:
            self._lock.release()


@dataclass(frozen=True)
class Simulator:
    """:func:`simulate` with everything built once: the integrator and the outputs.

    Build with :func:`make_simulator`; ``outputs`` is :func:`output_map`.
    A Simulator evaluates in memory of its own (no numpy-CasADi conversions):
    use one per thread.
    """

    model: Model
    sim: Simulation
    integrator: ca.Function
    outputs: ca.Function
    buffers: _Buffers | None = field(default=None, repr=False, compare=False)

    def __call__(self, p: np.ndarray) -> Trajectory:
        """The trajectory at parameters ``p`` (IntegrationError as :func:`simulate`)."""
        if self.buffers is None:
            return _run(self.model, self.sim, self.integrator, self.outputs, p)
        p = np.asarray(p, dtype=float).copy()
        X, Y = self.buffers.run(p, self.sim.integrator)
        return Trajectory(self.model, p, self.buffers.t.copy(), X, Y)


def make_simulator(model: Model, sim: Simulation,
                   settings: IntegratorSettings | None = None) -> Simulator:
    """A :class:`Simulator` (compiles on a cache miss: see :mod:`sepcasadi.runtime.compiled`).

    Raises
    ------
    IntegrationError
        Compiled code was asked for (``compiled: true``) and cannot be built.
    """
    integrator, outputs = make_integrator(model, sim, settings=settings), output_map(model, sim)
    return Simulator(model, sim, integrator, outputs,
                     _Buffers(model, integrator, outputs, output_grid(sim)))
