"""Integrator settings: one object for :func:`~sepcasadi.runtime.simulate.simulate` and the
:class:`~sepcasadi.runtime.evaluator.Evaluator`.

Three uses, three constructors:

- :meth:`IntegratorSettings.of` the problem's ``simulation`` section (what
  ``simulate`` integrates with);
- :meth:`IntegratorSettings.search` (the default): ``rtol = atol = 1e-8``,
  Adams with functional iteration (the separation ODE is not stiff), 2-4
  times cheaper than the problem's 1e-10 and moving the paper's metric by
  about 2e-6 m: what the worst-case search evaluates with;
- :meth:`IntegratorSettings.accurate`: the problem's tolerances tightened to
  at least 1e-10, BDF with Newton: the gradients reported at tight tolerance.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from sepcasadi.problem.schema import Simulation
from sepcasadi.runtime.compiler import find_compiler

#: ``simulation.integrator`` of the compiled Dormand-Prince 5(4) (``simulate`` only)
DOPRI5 = "dopri5"
#: fixed-step integrators ("rk") take steps of at most this length [s]
RK_STEP = 1e-4


@dataclass(frozen=True)
class IntegratorSettings:
    """CasADi integrator plugin and its settings.

    Attributes
    ----------
    plugin
        ``cvodes``, ``idas``, ``rk`` or ``collocation``.
    rtol, atol
        Tolerances of the adaptive plugins.
    method, iteration
        CVODES linear multistep method (``adams`` | ``bdf``) and nonlinear
        iteration (``functional`` | ``newton``).
    max_num_steps
        Step limit of the adaptive plugins.
    """

    plugin: str = "cvodes"
    rtol: float = 1e-8
    atol: float = 1e-8
    method: str = "adams"
    iteration: str = "functional"
    max_num_steps: int = 200000

    @classmethod
    def search(cls) -> IntegratorSettings:
        """The worst-case search's settings (see module)."""
        return cls()

    @classmethod
    def of(cls, sim: Simulation) -> IntegratorSettings:
        """The problem's ``simulation`` settings.

        ``method: adams`` runs with functional iteration (no Jacobian; 2x
        faster than BDF/Newton here at the same accuracy, ``benchmarks/``);
        ``bdf`` with Newton iteration. ``integrator: dopri5`` gives CVODES
        Adams at the same tolerances: only ``simulate`` runs the C
        Dormand-Prince (:mod:`sepcasadi.runtime.dopri5`), through
        :func:`~sepcasadi.runtime.simulate.make_integrator`.
        """
        if sim.integrator == DOPRI5:  # the C integrator has no derivatives: CVODES Adams
            return cls("cvodes", sim.rtol, sim.atol, "adams", "functional")
        iteration = "functional" if sim.method == "adams" else "newton"
        return cls(sim.integrator, sim.rtol, sim.atol, sim.method, iteration)

    @classmethod
    def accurate(cls, sim: Simulation, tight: float = 1e-10) -> IntegratorSettings:
        """The problem's tolerances, tightened to at least ``tight``, BDF with Newton."""
        return cls("cvodes", min(sim.rtol, tight), min(sim.atol, tight), "bdf", "newton")

    def tightened(self, tight: float = 1e-10) -> IntegratorSettings:
        """These settings with both tolerances at most ``tight``."""
        return replace(self, rtol=min(self.rtol, tight), atol=min(self.atol, tight))

    def options(self, interval: float | None = None) -> dict[str, object]:
        """CasADi ``integrator`` options.

        Parameters
        ----------
        interval
            Length of one output interval [s] (in the integrator's time):
            a fixed-step plugin takes steps of at most :data:`RK_STEP` in it.
        """
        if self.plugin in ("cvodes", "idas"):
            opts: dict[str, object] = {"abstol": self.atol, "reltol": self.rtol,
                                       "max_num_steps": self.max_num_steps}
            if self.plugin == "cvodes":
                opts.update(linear_multistep_method=self.method,
                            nonlinear_solver_iteration=self.iteration)
            return opts
        if self.plugin == "rk" and interval is not None:
            return {"number_of_finite_elements": max(1, int(math.ceil(interval / RK_STEP)))}
        return {}

    def as_dict(self) -> dict[str, object]:
        """The settings by name (for summaries)."""
        return {"plugin": self.plugin, "rtol": self.rtol, "atol": self.atol,
                "method": self.method, "iteration": self.iteration,
                "max_num_steps": self.max_num_steps}


def use_compiled(compiled: bool | str | None) -> bool:
    """Whether to run on compiled C: ``simulation.compiled`` resolved.

    True / False as given; ``"auto"`` (or None): True when a C compiler is
    found (``$CC``, else ``cc``), else False.
    """
    if compiled is None or compiled == "auto":
        return find_compiler() is not None
    return bool(compiled)
