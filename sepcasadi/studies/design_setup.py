"""What the design study builds from a problem: variables, the design Functions, the
worst-case search at a fixed design (nothing solved here).

Parameters. The evaluator's free parameters are the designed model
parameters followed by the uncertainty box's (``theta = [G x + b, w]``,
``G`` the 0/1 map from design variables to the parameters they set, ``b``
the problem-file values of parameters set by a shift variable, zero
elsewhere), so one set
of integrator Functions serves every design and scenario; derivatives are
CVODES' sensitivities in ``x`` (forward, ``len(x)`` directions) for the
design NLP and in ``w`` (adjoint) for the worst-case search.

The metric is the hazard metric's differentiable grid form
(:mod:`sepcasadi.runtime.hazard_grid`): per strap-on the entries
``[c(t_release), c_k inside the interval, c(t_clear)]``; the metric is
their minimum over every strap-on. With a tip-off limit, each strap-on's
tip-off rate from the same histories (:mod:`sepcasadi.studies.design_tipoff`).
"""

from __future__ import annotations

import fnmatch
from dataclasses import dataclass

import casadi as ca
import numpy as np

from sepcasadi.errors import CompileError, NumericalFailure, ProblemError
from sepcasadi.model.model import Model
from sepcasadi.problem.design import Design
from sepcasadi.problem.schema import Problem
from sepcasadi.runtime.evaluator import Evaluator, make_evaluator
from sepcasadi.runtime.hazard_grid import GridHazardMetric, hazard_function
from sepcasadi.runtime.settings import IntegratorSettings
from sepcasadi.runtime.simulate import output_grid
from sepcasadi.solvers.box import UncertainBox
from sepcasadi.solvers.design_nlp import DesignFunctions
from sepcasadi.solvers.formulation import EntryFamily, structurally_constant
from sepcasadi.studies.design_tipoff import grid_tipoff_function, opening_outputs

SPRING_STIFFNESS = "strapons.*.springs.*.stiffness"
#: [m] what a tip-off rate at twice its limit weighs in the worst-case family's
#: entries (the NLP's LENGTH_SCALE: a unit of violation of either requirement)
TIPOFF_LENGTH = 0.1


@dataclass(frozen=True)
class DesignSetup:
    """The built design problem (see module)."""

    model: Model
    design: Design
    box: UncertainBox
    variables: tuple[str, ...]  # design variable names
    parameters: tuple[str, ...]  # designed model parameters
    G: np.ndarray  # (len(parameters), len(variables)): parameters = G @ x + offset
    offset: np.ndarray  # problem-file values of parameters of shift variables, else 0
    evaluator: Evaluator  # theta = [parameters, box.names]
    metric: GridHazardMetric
    functions: DesignFunctions
    springs: tuple[tuple[str, str], ...]  # (stiffness, compression) names of every spring
    tipoff_limit: float | None = None  # [rad/s] the requirement (None: none)

    def parameters_of(self, x: np.ndarray) -> np.ndarray:
        """Values of the designed parameters at design ``x``."""
        return self.G @ np.asarray(x, float) + self.offset

    def p_of(self, x: np.ndarray, w: np.ndarray | None = None) -> np.ndarray:
        """Full parameter vector at design ``x`` and scenario ``w`` (default nominal)."""
        w = self.box.nominal if w is None else w
        return self.evaluator.p_of(np.concatenate([self.parameters_of(x), w]))

    def x_of(self, p: np.ndarray) -> np.ndarray:
        """The design variables of a parameter vector (each its group's mean)."""
        vals = np.asarray(p, float)[[self.model.params.index(n) for n in self.parameters]]
        return (self.G.T @ (vals - self.offset)) / self.G.sum(axis=0)

    def assignment(self, x: np.ndarray) -> dict[str, float]:
        """Problem-file path -> value of every designed parameter (for ``--set``)."""
        return {_path(n): float(v)
                for n, v in zip(self.parameters, self.parameters_of(x), strict=True)}


def _path(name: str) -> str:
    """Problem-file path of a parameter name (``a.b[1]`` -> ``a.b.1``)."""
    return name.replace("[", ".").replace("]", "").replace(",", ".")


def resolve_variables(design: Design, model: Model,
                      box: UncertainBox) -> tuple[tuple[str, ...], np.ndarray, np.ndarray]:
    """Designed parameters, the map ``G`` and the offset ``b`` from the variables' patterns
    (each matched against a parameter's name and its problem-file path).

    Raises
    ------
    ProblemError
        A pattern matching no parameter, a parameter set by two variables or
        also in the uncertainty box, a group with unequal nominal values.
    """
    params: list[str] = []
    owner: list[int] = []
    for i, var in enumerate(design.variables):
        for j, pattern in enumerate(var.parameters):
            found = [n for n in model.params.names
                     if fnmatch.fnmatchcase(n, pattern) or fnmatch.fnmatchcase(_path(n), pattern)]
            key = f"design.variables.{i}.parameters.{j}"
            if not found:
                raise ProblemError(f"{key}: no model parameter matches {pattern!r}")
            for n in found:
                if n in params:
                    if owner[params.index(n)] != i:
                        raise ProblemError(f"{key}: {n!r} is also set by variable "
                                           f"{design.variables[owner[params.index(n)]].name!r}")
                    continue
                if n in box.names:
                    raise ProblemError(f"{key}: {n!r} is also in the uncertainty box")
                params.append(n)
                owner.append(i)
    G = np.zeros((len(params), len(design.variables)))
    G[np.arange(len(params)), owner] = 1.0
    nominal = model.params.nominal()
    offset = np.array([float(nominal[model.params.index(n)]) if design.variables[i].shift
                       else 0.0 for n, i in zip(params, owner, strict=True)])
    return tuple(params), G, offset


def _spring_pairs(model: Model) -> tuple[tuple[str, str], ...]:
    stiff = [n for n in model.params.names if fnmatch.fnmatchcase(n, SPRING_STIFFNESS)]
    return tuple((k, k[: -len("stiffness")] + "compression") for k in stiff)


def _entries(metric: GridHazardMetric, grid: np.ndarray, Y: ca.MX,
             tipoff: bool) -> tuple[ca.MX, ca.MX, ca.MX]:
    """Every strap-on's grid entries (stacked), clearance when clear and (``tipoff``)
    tip-off rate [rad/s], from histories: ``metric.outputs``, then (``tipoff``) the
    opening angles, one per strap-on in ``metric.strapons`` order."""
    n = len(grid)
    entries, at_clear, rates = [], [], []
    rate_of = grid_tipoff_function(grid) if tipoff else None
    for j, (i_c, i_s, i_m) in enumerate(metric.rows):
        s = Y[i_s, :].T if i_s is not None else ca.MX.zeros(n)
        out = hazard_function(n)(t=ca.DM(grid), c=Y[i_c, :].T, s=s, m=Y[i_m, :].T)
        entries.append(out["entries"])
        at_clear.append(out["clearance_at_clear"])
        if rate_of is not None:
            a = Y[len(metric.outputs) + j, :].T
            rates.append(rate_of(a, s, out["t_release"]))
    return ca.vertcat(*entries), ca.vertcat(*at_clear), ca.vertcat(*rates)


def _outputs(setup_metric: GridHazardMetric, model: Model, tipoff: bool) -> tuple[str, ...]:
    if not tipoff:
        return setup_metric.outputs
    opening = dict(zip(model.strapon_names, opening_outputs(model), strict=True))
    return (*setup_metric.outputs, *(opening[s] for s in setup_metric.strapons))


def design_outputs(problem: Problem, model: Model) -> tuple[str, ...]:
    """The outputs the design's evaluator carries (those its compiled backend holds)."""
    d = problem.design
    tipoff = d is not None and d.requirements.max_tipoff_rate_deg_s is not None
    return _outputs(GridHazardMetric.of(model), model, tipoff)


def _spring_functions(setup_p: dict[str, ca.MX], springs, model: Model, x: ca.MX,
                      base_p: np.ndarray) -> tuple[ca.Function, ca.Function]:
    def value(name: str) -> ca.MX | float:
        return setup_p[name] if name in setup_p else float(base_p[model.params.index(name)])

    forces = ca.vertcat(*[value(k) * value(d) for k, d in springs]) if springs else ca.MX(0, 1)
    energy = sum((0.5 * value(k) * value(d) ** 2 for k, d in springs), ca.MX(0))
    return (ca.Function("spring_energy", [x], [energy], ["x"], ["E"]),
            ca.Function("spring_forces", [x], [forces], ["x"], ["F"]))


def build_design(problem: Problem, model: Model, box: UncertainBox,
                 settings: IntegratorSettings | None = None) -> DesignSetup:
    """The design Functions of ``problem.design`` (ProblemError if there is none)."""
    design = problem.design
    if design is None:
        raise ProblemError("design: the problem has no design section")
    params, G, offset = resolve_variables(design, model, box)
    springs = _spring_pairs(model)
    if not springs:
        raise ProblemError("design: the model has no springs to design")
    metric = GridHazardMetric.of(model)
    limit_deg = design.requirements.max_tipoff_rate_deg_s
    tipoff = limit_deg is not None
    outputs = _outputs(metric, model, tipoff)
    try:
        ev = make_evaluator(model, output_grid(problem.simulation), (*params, *box.names),
                            settings or IntegratorSettings.search(),
                            backend="compiled" if problem.simulation.compiled else "vm",
                            outputs=outputs)
    except CompileError as exc:
        raise NumericalFailure(f"simulation.compiled: {exc}") from None
    x = ca.MX.sym("x", G.shape[1])
    w = ca.MX.sym("w", len(box))
    # without shift variables or a tip-off limit, the very graph of the stiffness and
    # compression design (IPOPT's path over the clearance cliff is that sensitive)
    designed = ca.mtimes(ca.DM(G), x) + (ca.DM(offset) if np.any(offset) else 0)
    entries, at_clear, rates = _entries(metric, ev.grid,
                                        ev.history_function(outputs)(ca.vertcat(designed, w)),
                                        tipoff)
    clearance = ca.Function("design_clearance", [x, w],
                            [entries, at_clear, *([rates] if tipoff else [])], ["x", "w"],
                            ["entries", "at_clear", *(["tipoff"] if tipoff else [])])
    by_name = {n: ca.mtimes(ca.DM(G[i:i + 1, :]), x) + (offset[i] if offset[i] else 0)
               for i, n in enumerate(params)}
    energy, forces = _spring_functions(by_name, springs, model, x, ev.base_p)
    lower = np.array([v.low for v in design.variables])
    upper = np.array([v.high for v in design.variables])
    return DesignSetup(model, design, box, tuple(v.name for v in design.variables), params, G,
                       offset, ev, metric,
                       DesignFunctions(clearance, energy, forces, lower, upper), springs,
                       None if limit_deg is None else float(np.radians(limit_deg)))


def worst_case_family(setup: DesignSetup, x: np.ndarray, clear_shift: float | None = None,
                      tipoff_target: float | None = None, screen: bool = True) -> EntryFamily:
    """The hazard entries as functions of the box point ``w`` at the fixed design ``x``.

    With ``clear_shift`` given, each strap-on's clearance when clear plus
    ``clear_shift`` is appended as a further entry: with ``clear_shift =
    target - clearance_at_clear_m`` the family's minimum is at least
    ``target`` exactly when both requirements hold. With a tip-off limit
    ``L`` and ``tipoff_target`` given, each strap-on's rate ``r`` adds the
    entries ``target + (L - r) c`` and ``target + (L + r) c`` (``c =``
    :data:`TIPOFF_LENGTH` ``/ L``): at least ``target`` exactly when
    ``|r| <= L``. Entry ``e`` is selected by the one-hot ``q = e_e``; the
    screening Function linearises every entry (forward sensitivities in ``w``;
    ``screen=False``: none, its symbolic Jacobian is not built, ~0.5 s).
    """
    ev = setup.evaluator
    ev_w = make_evaluator(setup.model, ev.grid, setup.box.names, ev.settings,
                          base_p=setup.p_of(x), backend=ev.backend or "vm")
    w = ca.MX.sym("w", len(setup.box))
    tipoff = setup.tipoff_limit is not None
    outputs = _outputs(setup.metric, setup.model, tipoff)
    entries, at_clear, rates = _entries(setup.metric, ev.grid,
                                        ev_w.history_function(outputs)(w), tipoff)
    strapons = setup.metric.strapons
    labels = [f"{s} entry {k}" for s in strapons
              for k in range(entries.size1() // len(strapons))]
    if clear_shift is not None:
        entries = ca.vertcat(entries, at_clear + clear_shift)
        labels += [f"{s} clearance when clear (shifted)" for s in strapons]
    if tipoff and tipoff_target is not None:
        lim, c = setup.tipoff_limit, TIPOFF_LENGTH / setup.tipoff_limit
        entries = ca.vertcat(entries, tipoff_target + (lim - rates) * c,
                             tipoff_target + (lim + rates) * c)
        labels += [f"{s} tip-off rate {side} (shifted)" for side in ("nose out", "nose in")
                   for s in strapons]
    values = ca.Function("hazard_entries", [w], [entries], ["theta"], ["c"])
    n = entries.size1()
    q = ca.MX.sym("q", n)
    objective = ca.Function("hazard_entry", [w, q], [ca.dot(q, values(w))], ["theta", "q"], ["y"])
    lin = (ca.Function("screen", [w], [entries, ca.jacobian(entries, w)], ["theta"],
                       ["c", "jac"]) if screen else None)
    return EntryFamily(objective=objective, values=values, q_table=np.eye(n),
                       constant=structurally_constant(values), labels=tuple(labels),
                       screen=lin, screen_entries=tuple(range(n)) if screen else ())
