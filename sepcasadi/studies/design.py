"""Spring design by NLP (IPOPT), robust to the uncertainty box, verified.

What is designed. The variables of ``problem.design`` (each sets a group
of model parameters: stiffnesses, compressions) within their bounds; the
NLP (:mod:`sepcasadi.solvers.design_nlp`) minimises the stored spring
energy or the peak spring force subject to the hazard metric's
``min_clearance_m >= required`` (its differentiable grid form, every
strap-on), the optional ``clearance_at_clear_m`` and the structural force
limit, or maximises the margin within a budget.

Robustness: scenario iteration. "For every point of the uncertainty box"
is a semi-infinite constraint. Starting from the nominal point as the only
scenario: solve the design NLP over the scenarios; search the worst case
of the box at its design (:mod:`sepcasadi.studies.design_worst`); if it is
below the requirement (by more than ``tolerance``) add it as a scenario
and repeat. Each new scenario cuts off the previous design (it violates
the requirement there), and the iteration stops when the worst-case
search at the design finds nothing below the requirement: that search is
the certificate, as strong as the search (every corner of a box of at most
2^12 corners is evaluated, plus sampled and NLP points). Beyond
``design.max_scenarios`` scenarios the design is reported not certified.

Verification. The design (and the problem file's own springs, for
comparison) is re-simulated at tight tolerance, nominal and at its worst
case, and the reported hazard metric (refined between output times) is
checked against the requirement. The grid form the NLP constrains can
exceed the reported value by the sampling error (``max|c''| dt^2 / 8``, a
few mm where a nose slides past the core's base); if the verified value
falls short, the NLP's requirement is raised by the shortfall and the
design re-solved (``max_polish`` times), never reported failing its own
check.

Tip-off rate. With ``requirements.max_tipoff_rate_deg_s`` every strap-on's
tip-off rate (:mod:`sepcasadi.studies.design_tipoff`) is bounded in every
scenario of the NLP and enters the worst-case search; the re-simulation
computes it exactly and, should it exceed the limit (beyond the
certificate's tolerance), the NLP's limit is lowered by the excess and the
design re-solved, as for the clearance.

Infeasible. If the NLP finds no design within the bounds, the largest
margin the bounds allow (over the same scenarios, within the other
requirements) is solved for and reported with ``feasible: False``.

Trade curve (``DesignOptions.trade``, ``--trade-curve``; off by default: it
takes several times the design's own time). The margins of
``design.trade_margins_m`` are solved nearest the study's own first, each
warm-started from the nearest converged design (with every box point found
so far as a scenario); if IPOPT does not
converge, the design halfway between is solved first (continuation in the
margin, two halvings at most). Each solve tries the warm start, the best
candidate start (default and cautious settings), then trust-region solves
from both (:func:`~sepcasadi.solvers.design_nlp.trust_region_solve`: IPOPT
in a small box moved along, so that it cannot jump across the clearance
cliff). A point where none converges is reported with
``optimal`` (``nlp_converged``) False: a feasible upper bound of the least
energy, not a design.
"""

from __future__ import annotations

import time
from dataclasses import replace
from types import MappingProxyType

import numpy as np

from sepcasadi.errors import IntegrationError, NumericalFailure, ProblemError
from sepcasadi.model.build import build_model
from sepcasadi.problem.schema import Problem
from sepcasadi.runtime.hazard import HazardEvaluator, hazard_metric
from sepcasadi.runtime.progress import SILENT, Progress
from sepcasadi.runtime.settings import IntegratorSettings, use_compiled
from sepcasadi.runtime.simulate import make_simulator
from sepcasadi.solvers.box import UncertainBox, uncertainty_box
from sepcasadi.solvers.design_nlp import DesignSolution, build_design_nlp
from sepcasadi.solvers.formulation import SUCCESS_STATUSES
from sepcasadi.studies.compile_notice import compile_step
from sepcasadi.studies.design_loop import Loop, LoopOutcome, robust_loop
from sepcasadi.studies.design_result import (
    Assessment,
    DesignOptions,
    DesignResult,
    TradePoint,
)
from sepcasadi.studies.design_setup import (
    TIPOFF_LENGTH,
    DesignSetup,
    build_design,
    design_outputs,
)
from sepcasadi.studies.design_tipoff import TipoffCheck
from sepcasadi.studies.design_worst import worst_at
from sepcasadi.studies.worst_case import accurate_simulation

__all__ = ["DesignOptions", "DesignResult", "run_design"]


def _box(problem: Problem, model) -> UncertainBox:
    if problem.design is not None and problem.design.robust:
        return uncertainty_box(problem, model)
    empty = np.zeros(0)
    return UncertainBox((), empty, empty.copy(), empty.copy(), ())


class _Verifier:
    """Tight-tolerance re-simulation and the reported hazard metric (built once)."""

    def __init__(self, problem: Problem, setup: DesignSetup) -> None:
        self.setup = setup
        self.sim = accurate_simulation(problem.simulation)
        try:
            self.simulator = make_simulator(setup.model, self.sim)
        except IntegrationError as exc:
            raise NumericalFailure(str(exc)) from None
        self.hazard = HazardEvaluator.of(setup.model, problem.simulation.n_output)
        self.tipoff = TipoffCheck(setup.model)

    def run(self, x: np.ndarray, w: np.ndarray, what: str):
        try:
            traj = self.simulator(self.setup.p_of(x, w))
        except IntegrationError as exc:
            raise NumericalFailure(f"design: re-simulation of the {what}: {exc}") from None
        return traj, hazard_metric(traj, self.hazard)

    def assess(self, x: np.ndarray, worst_theta: np.ndarray,
               worst_value: float | None) -> Assessment:
        su = self.setup
        nominal, h_nom = self.run(x, su.box.nominal, "nominal case")
        worst, h_w = self.run(x, worst_theta, "worst case")
        forces = np.array(su.functions.forces(x)).ravel()
        return Assessment(np.asarray(x, float).copy(), float(su.functions.energy(x)),
                          float(forces.max()), nominal, worst, h_nom, h_w,
                          np.asarray(worst_theta, float).copy(), worst_value,
                          self.tipoff.at_release(nominal, h_nom),
                          self.tipoff.at_release(worst, h_w))


def _with_compiled(problem: Problem, compiled: bool | None) -> Problem:
    if compiled is None:
        return problem
    sim = problem.simulation.model_copy(update={"compiled": compiled})
    return problem.model_copy(update={"simulation": sim})


def _best_margin(loop: Loop, scenarios: list[np.ndarray], x0: np.ndarray) -> DesignSolution:
    """The largest margin the bounds allow over ``scenarios`` (the infeasible report)."""
    d = loop.setup.design
    nlp = build_design_nlp(loop.setup.functions, np.array(scenarios), "max_margin",
                           d.requirements.clearance_at_clear_m,
                           d.requirements.peak_spring_force, ipopt_options=loop.ipopt,
                           tipoff_limit=loop.tipoff_limit)
    return nlp.solve(x0)


def _verified(check: Assessment, target: float, r_clear: float | None) -> float:
    """The verified requirement-equivalent margin: the reported ``min_clearance_m``, and
    the reported ``clearance_at_clear_m`` shifted by ``target - r_clear`` if required."""
    hazards = (check.nominal_hazard, check.worst_hazard)
    got = min(h.min_clearance_m for h in hazards)
    if r_clear is not None:
        got = min(got, min(b.clearance_at_clear_m for h in hazards for b in h.bodies)
                  - r_clear + target)
    return got


def _tipoff_excess(loop: Loop, check: Assessment) -> float:
    """[rad/s] by how much the verified tip-off rate exceeds the limit beyond the
    tolerance (the certificate's, in the shifted units of
    :func:`~sepcasadi.studies.design_setup.worst_case_family`); 0 if within."""
    lim = loop.setup.tipoff_limit
    if lim is None:
        return 0.0
    return max(0.0, check.max_tipoff_rate - lim * (1.0 + loop.tolerance / TIPOFF_LENGTH))


def _polished(loop: Loop, verifier: _Verifier, required: float, x0: np.ndarray,
              scenarios: list[np.ndarray], max_polish: int,
              warm: bool = False) -> tuple[LoopOutcome, Assessment]:
    """Scenario iteration, then verification; the NLP's requirement raised on a shortfall."""
    pad, steps = 0.0, ()
    for _ in range(max_polish + 1):
        out = robust_loop(loop, required + pad, x0, scenarios, warm)
        out = replace(out, steps=steps + out.steps)
        steps = out.steps
        if not out.feasible:
            break
        check = verifier.assess(out.x, out.worst.theta, out.worst.value)
        target = out.margin if loop.kind == "max_margin" else required
        got = _verified(check, target, loop.setup.design.requirements.clearance_at_clear_m)
        excess = _tipoff_excess(loop, check)
        if got >= target - loop.tolerance and excess == 0.0:
            return out, check
        if got < target - loop.tolerance:
            pad += target - got + loop.tolerance
        if excess > 0.0:  # the NLP's sampled rate fell short of the exact one
            loop = replace(loop, tipoff_limit=loop.tipoff_limit - excess
                           - loop.setup.tipoff_limit * loop.tolerance / TIPOFF_LENGTH)
        x0, scenarios, warm = out.x, list(out.scenarios), True
    else:
        out = LoopOutcome(False, "the verified margin stays below the requirement after "
                          f"{max_polish} re-solves", out.x, out.margin, out.worst,
                          out.scenarios, out.steps)
    if out.worst is None:  # the NLP found no design: assess where it ended, nominally
        return out, verifier.assess(out.x, loop.setup.box.nominal, None)
    return out, verifier.assess(out.x, out.worst.theta, out.worst.value)


def _converged(out: LoopOutcome) -> bool:
    return out.feasible and bool(out.steps) and out.steps[-1].nlp_status in SUCCESS_STATUSES


def _continued(loop: Loop, verifier: _Verifier, start: tuple[float, np.ndarray], required: float,
               scenarios: list[np.ndarray], max_polish: int,
               depth: int = 2) -> tuple[LoopOutcome, Assessment, list[float]]:
    """The design at ``required`` warm-started from a converged design ``start = (its
    margin, x)``; if IPOPT does not converge, continuation in the margin: the design
    halfway first (up to ``depth`` halvings), then this one from it. Returns the
    outcome, its assessment and the intermediate margins solved."""
    out, check = _polished(loop, verifier, required, start[1], scenarios, max_polish,
                           warm=True)
    if _converged(out) or depth == 0 or abs(required - start[0]) < 1e-4:
        return out, check, []
    half = 0.5 * (start[0] + required)
    mid, _, path = _continued(loop, verifier, start, half, scenarios, max_polish, depth - 1)
    if not _converged(mid):
        return out, check, path + [half]
    again, check2, rest = _continued(loop, verifier, (half, mid.x), required,
                                     list(mid.scenarios), max_polish, depth - 1)
    steps = out.steps + mid.steps + again.steps
    if _converged(again) or not out.feasible:
        return replace(again, steps=steps), check2, path + [half] + rest
    return replace(out, steps=steps), check, path + [half] + rest


def _trade(loop: Loop, verifier: _Verifier, margins, anchor: tuple[float, np.ndarray],
           scenarios, max_polish: int, progress: Progress) -> tuple[TradePoint, ...]:
    """The trade curve: each margin from the nearest converged design (the study's own
    first), by :func:`_continued`; every box point found is kept as a scenario."""
    order = sorted(range(len(margins)), key=lambda i: abs(float(margins[i]) - anchor[0]))
    anchors = [anchor]
    scen = [np.asarray(w, float) for w in scenarios]
    points: dict[int, TradePoint] = {}
    bar = progress.task("trade curve", len(margins))
    try:
        for i in order:
            r = float(margins[i])
            start = min(anchors, key=lambda a: abs(a[0] - r))
            out, check, path = _continued(loop, verifier, start, r, list(scen), max_polish)
            converged = _converged(out)
            if converged:
                anchors.append((r, out.x.copy()))
            scen += [w for w in out.scenarios if not any(np.allclose(w, v) for v in scen)]
            how = (f"warm start from the {start[0]:.3f} m design"
                   + (f", continuation via {', '.join(f'{m:.3f}' for m in path)} m"
                      if path else ""))
            points[i] = TradePoint(
                r, out.feasible, out.x.copy(), check.energy if out.feasible else None,
                check.nominal_hazard.min_clearance_m,
                check.worst_hazard.min_clearance_m if out.worst is not None else None,
                len(out.scenarios),
                note=f"{out.reason}; {how}"
                + (f" (last NLP: {out.steps[-1].nlp_status})" if out.steps else ""),
                optimal=converged, max_tipoff_rate_deg_s=float(np.degrees(check.max_tipoff_rate)))
            bar.update(1)
    finally:
        bar.close()
    return tuple(points[i] for i in range(len(margins)))


def run_design(problem: Problem, options: DesignOptions | None = None,
               progress: Progress = SILENT) -> DesignResult:
    """The whole study (see module); NumericalFailure instead of an unverified design."""
    opts = options or DesignOptions()
    if problem.design is None:
        raise ProblemError("design: the problem has no design section")
    d = problem.design
    clock: dict[str, float] = {}
    tic = time.perf_counter()
    problem = _with_compiled(problem, opts.compiled)
    model = build_model(problem)
    done = compile_step(progress, "the design evaluator", model,
                        design_outputs(problem, model), use_compiled(problem.simulation.compiled))
    setup = build_design(problem, model, _box(problem, model), opts.search)
    done()
    verifier = _Verifier(problem, setup)
    loop = Loop.of(setup, opts, progress)
    x_paper = np.clip(setup.x_of(model.params.nominal()), setup.functions.lower,
                      setup.functions.upper)
    clock["build_s"] = time.perf_counter() - tic

    tic = time.perf_counter()
    required = d.requirements.min_clearance_m
    out, check = _polished(loop, verifier, required, x_paper, [setup.box.nominal],
                           opts.max_polish)
    best_margin = out.margin if loop.kind == "max_margin" else None
    if not out.feasible and out.infeasible:
        sol = _best_margin(loop, list(out.scenarios), out.x)
        w = worst_at(setup, sol.x, out.scenarios, opts.worst) if setup.box.names else None
        check = verifier.assess(sol.x, w.theta if w else setup.box.nominal,
                                w.value if w else None)
        best_margin = min(check.nominal_hazard.min_clearance_m,
                          check.worst_hazard.min_clearance_m)
        out = out.replace_x(sol.x)
    clock["design_s"] = time.perf_counter() - tic

    tic = time.perf_counter()
    paper = None
    if opts.paper:
        w = worst_at(setup, x_paper, (), opts.worst) if setup.box.names else None
        paper = verifier.assess(x_paper, w.theta if w else setup.box.nominal,
                                w.value if w else None)
    clock["paper_s"] = time.perf_counter() - tic

    tic = time.perf_counter()
    trade = ()
    trade_computed = bool(opts.trade and d.trade_margins_m and loop.kind == "energy")
    if trade_computed:
        trade = _trade(loop, verifier, d.trade_margins_m, (required, out.x), out.scenarios,
                       opts.max_polish, progress)
    clock["trade_s"] = time.perf_counter() - tic
    return DesignResult(
        problem_name=problem.name, objective=d.objective, variables=setup.variables,
        lower=setup.functions.lower, upper=setup.functions.upper, feasible=out.feasible,
        reason=out.reason, required_margin_m=required, x=out.x,
        assignment=MappingProxyType(setup.assignment(out.x)), best_margin_m=best_margin,
        design=check, paper=paper,
        paper_assignment=MappingProxyType(setup.assignment(x_paper)) if paper else None,
        box_names=setup.box.names, scenarios=tuple(out.scenarios),
        steps=tuple(out.steps), trade=trade, robust=bool(setup.box.names),
        search_settings=opts.search, verify_settings=IntegratorSettings.of(verifier.sim),
        solver=MappingProxyType(loop.solver_info(out)), timings_s=MappingProxyType(clock),
        requirements=MappingProxyType(d.requirements.model_dump()),
        trade_computed=trade_computed)
