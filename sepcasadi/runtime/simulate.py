"""Numeric runs of the model through CasADi integrators."""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from sepcasadi import names
from sepcasadi.errors import CompileError, IntegrationError
from sepcasadi.model.model import Model
from sepcasadi.problem.schema import Simulation
from sepcasadi.runtime.compiled import compiled_dae, compiled_output_map, dae_function
from sepcasadi.runtime.settings import IntegratorSettings, use_compiled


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
    """
    grid = output_grid(sim) if grid is None else grid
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
    return model.outputs.map(n)


def simulate(model: Model, p: np.ndarray, sim: Simulation,
             integrator: ca.Function | None = None,
             settings: IntegratorSettings | None = None,
             outputs: ca.Function | None = None) -> Trajectory:
    """Integrate from the model's initial state at parameters ``p``.

    ``integrator`` (from :func:`make_integrator`) and ``outputs`` (from
    :func:`output_map`) are reused if given, else built (``settings``
    default to the problem's). Building costs tens of milliseconds even on a
    cache hit (the compiled libraries are looked up and verified): in a loop,
    pass both, or use :func:`make_simulator`.

    Raises
    ------
    IntegrationError
        The integrator failed (the attitude has no singular value: a body may
        tumble through any angle).
    """
    grid = output_grid(sim)
    integ = make_integrator(model, sim, grid, settings) if integrator is None else integrator
    outs = output_map(model, sim, len(grid)) if outputs is None else outputs
    return _run(model, sim, integ, outs, p)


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
        raise IntegrationError(f"integrator {plugin} failed: "
                               f"{str(exc).splitlines()[-1]}") from None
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


@dataclass(frozen=True)
class Simulator:
    """:func:`simulate` with everything built once: the integrator and the outputs.

    Build with :func:`make_simulator`; ``outputs`` is :func:`output_map`.
    """

    model: Model
    sim: Simulation
    integrator: ca.Function
    outputs: ca.Function

    def __call__(self, p: np.ndarray) -> Trajectory:
        """The trajectory at parameters ``p`` (IntegrationError as :func:`simulate`)."""
        return _run(self.model, self.sim, self.integrator, self.outputs, p)


def make_simulator(model: Model, sim: Simulation,
                   settings: IntegratorSettings | None = None) -> Simulator:
    """A :class:`Simulator` (compiles on a cache miss: see :mod:`sepcasadi.runtime.compiled`).

    Raises
    ------
    IntegrationError
        Compiled code was asked for (``compiled: true``) and cannot be built.
    """
    return Simulator(model, sim, make_integrator(model, sim, settings=settings),
                     output_map(model, sim))
