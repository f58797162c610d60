"""The worst case of the uncertainty box by NLP, verified.

What is minimised. The hazard metric (:mod:`sepcasadi.runtime.hazard`) in
its differentiable grid form (:class:`~sepcasadi.runtime.hazard_grid.GridHazardMetric`):
per strap-on, ``min_clearance_m``, the minimum clearance to the core from
the end of its spring stroke until it is clear of the core (or, with
``WorstCaseOptions.objective = "clearance_at_clear_m"``, the clearance at
the moment it is clear); the minimum over every strap-on (or one,
``WorstCaseOptions.strapon``). ``objective = "window"`` minimises the
old window metric over ``analysis.window`` instead (an option for
gap build-up studies; the window must be set). The box is
``problem.uncertainty`` (every aero multiplier in ``[1 - f, 1 + f]`` plus
any listed model parameters). The NLP (IPOPT, single shooting through
CVODES with adjoint sensitivities, :mod:`sepcasadi.solvers`, entries
:mod:`sepcasadi.solvers.hazard_entries`) runs at search tolerances from
several starts; the optimum is re-simulated with
:func:`sepcasadi.runtime.simulate.simulate` at tight tolerance and the
metric evaluated on it must agree with the search (``verify_tolerance``).

Checks against the NLP: (a) the nominal point, (b) the paper's heuristic
on the hazard metric (every multiplier ``f`` worse in the direction of its
own strap-on's derivative at nominal,
:func:`~sepcasadi.studies.worst_case_checks.heuristic_theta`), (c) every
corner of the box when there are at most 2^12 (else of the 12 most
influential parameters, the others nominal), (d) a Latin-hypercube sample.
The NLP must be no worse than all of them (its starts include the best
corner and sample), else the study fails rather than report an unverified
worst case. The reported hazard metric of the nominal, heuristic and worst
cases (times, parts, refined between samples) is
:func:`~sepcasadi.runtime.hazard.hazard_metric` of their accurate runs.

Then: the derivative of the metric with respect to every uncertain
parameter at nominal and at the worst case (AD through CVODES at tight
tolerance), the aero model's validity along each case (|beta| up to the
clear time against the fits' limit, a warning when exceeded), and the
robustness margin (:mod:`sepcasadi.studies.worst_case_margin`,
:mod:`sepcasadi.solvers.continuation`): the widening at which a collision
first becomes possible, by continuation with warm starts; None when the
nominal case collides already.

Status (:data:`~sepcasadi.studies.worst_case_result.STATUSES`): when the
nominal case's verdict is a collision the status is ``nominal_collides``,
when the box minimum reaches the floor (the bodies' axes cross, ``-(R_core
+ R_strapon)``, -1 m on the paper's bodies) it is ``floor``: answers, not
solver failures (IPOPT has nothing to resolve on the floor, whatever its
return status). Then the study also finds the earliest first contact over
the box, verified by re-simulation
(:mod:`sepcasadi.studies.worst_case_contact`), and the margin is none with
its reason.

Speed: the search runs on compiled C when ``simulation.compiled`` is true,
or "auto" (the default) and a C compiler is present
(:mod:`sepcasadi.runtime.compiled`); on CasADi's VM otherwise. The
verification re-simulates on the VM.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from sepcasadi import names
from sepcasadi.errors import CompileError, IntegrationError, NumericalFailure, ProblemError
from sepcasadi.model.build import build_model
from sepcasadi.model.model import Model
from sepcasadi.problem.schema import Problem, Simulation
from sepcasadi.runtime.evaluator import Evaluator, make_evaluator
from sepcasadi.runtime.hazard import HazardEvaluator, HazardMetric, hazard_metric
from sepcasadi.runtime.hazard_grid import GridHazardMetric
from sepcasadi.runtime.metrics import Metric, MetricValue, window_metric
from sepcasadi.runtime.output_names import all_clearances, clearance_labels
from sepcasadi.runtime.progress import SILENT, Progress
from sepcasadi.runtime.settings import IntegratorSettings, use_compiled
from sepcasadi.runtime.simulate import Simulator, Trajectory, make_simulator, output_grid
from sepcasadi.solvers.box import MAX_CORNER_DIMENSION, UncertainBox, uncertainty_box
from sepcasadi.solvers.entries import entry_family
from sepcasadi.solvers.formulation import EntryFamily, WorstCaseNLP, build_worst_case_nlp
from sepcasadi.solvers.hazard_entries import hazard_family
from sepcasadi.solvers.multistart import SearchResult, Start, multistart, screen_starts
from sepcasadi.studies.compile_notice import compile_step
from sepcasadi.studies.heuristic import heuristic_multipliers
from sepcasadi.studies.nominal import beta_limits
from sepcasadi.studies.worst_case_checks import (
    case_checks,
    heuristic_theta,
    overlap_floor,
    study_status,
)
from sepcasadi.studies.worst_case_contact import EarliestContact, earliest_contact
from sepcasadi.studies.worst_case_margin import margin_ends, margin_of
from sepcasadi.studies.worst_case_result import (
    PointCheck,
    Sensitivity,
    WorstCaseOptions,
    WorstCaseResult,
)

#: [m] a worst case this close to the clearance's lower bound ends the multistart
FLOOR_TOLERANCE = 1e-3

__all__ = ["SearchSetup", "WorstCaseOptions", "WorstCaseResult", "build_search",
           "run_worst_case"]


@dataclass(frozen=True)
class SearchSetup:
    """Everything the search needs, built and not yet solved."""

    model: Model
    box: UncertainBox
    evaluator: Evaluator
    metric: Metric
    strapons: tuple[str, ...]  # strap-ons of the metric
    family: EntryFamily
    nlp: WorstCaseNLP


def accurate_simulation(sim: Simulation, tight: float = 1e-10) -> Simulation:
    """``sim`` with rtol and atol tightened to at least ``tight``, on CasADi's VM.

    The verification runs on the VM even when the search runs on compiled C:
    one simulation is cheap, and it checks the compiled search against the
    symbolic model.
    """
    return sim.model_copy(update={"rtol": min(sim.rtol, tight), "atol": min(sim.atol, tight),
                                  "compiled": False})


def _metric_and_family(problem: Problem, model: Model, ev: Evaluator,
                       opts: WorstCaseOptions,
                       strapons: tuple[str, ...]) -> tuple[Metric, EntryFamily]:
    labels = clearance_labels(model)
    if opts.objective == "window":
        if problem.analysis.window is None:
            raise ProblemError("analysis.window: the window objective needs a window")
        metric = window_metric(model, problem.analysis.window, strapons)
        return metric, entry_family(ev, metric.outputs, metric.columns(ev.grid), labels=labels)
    if opts.objective not in ("min_clearance_m", "clearance_at_clear_m"):
        raise ProblemError(f"objective: {opts.objective!r} is not min_clearance_m, "
                           "clearance_at_clear_m or window")
    at_clear = opts.objective == "clearance_at_clear_m"
    metric = GridHazardMetric.of(model, strapons, at_clear)
    return metric, hazard_family(ev, strapons, opts.objective, labels=labels)


#: IPOPT settings of the study's search over :data:`~sepcasadi.solvers.formulation.
#: DEFAULT_IPOPT`: stop after 3 iterations at the acceptable level (IPOPT's 15 were 15 of
#: each start's ~19 iterations on the paper problem, the objective moving in its 5th
#: digit: the worst points are vertices, which the starts' own values already bound).
SEARCH_IPOPT = {"ipopt.acceptable_iter": 3}


def build_search(problem: Problem, options: WorstCaseOptions | None = None,
                 model: Model | None = None) -> SearchSetup:
    """Model, box, evaluator, metric, entries and the NLP (no IPOPT run)."""
    opts = options or WorstCaseOptions()
    model = build_model(problem) if model is None else model
    box = uncertainty_box(problem, model)
    strapons = model.strapon_names
    if opts.strapon is not None:
        if opts.strapon not in strapons:
            raise ProblemError(f"strapon: no strap-on named {opts.strapon!r} "
                               f"(have {', '.join(strapons)})")
        strapons = (opts.strapon,)
    compiled = use_compiled(problem.simulation.compiled if opts.compiled is None
                            else opts.compiled)
    try:
        ev = make_evaluator(model, output_grid(problem.simulation), box.names, opts.search,
                            backend="compiled" if compiled else "vm",
                            outputs=_compiled_outputs(model, opts))
    except CompileError as exc:
        raise NumericalFailure(f"simulation.compiled: {exc}") from None
    metric, family = _metric_and_family(problem, model, ev, opts, strapons)
    nlp = build_worst_case_nlp(family.objective, box, family.q_table[0],
                               ipopt_options={**SEARCH_IPOPT, **(opts.ipopt or {})})
    return SearchSetup(model, box, ev, metric, strapons, family, nlp)


def _compiled_outputs(model: Model, opts: WorstCaseOptions) -> tuple[str, ...]:
    """Outputs the compiled backend carries: the hazard rows of every strap-on."""
    if opts.objective == "window":
        return tuple(all_clearances(model))
    return GridHazardMetric.of(model).outputs


def _strapon(output: str) -> str:
    """The strap-on of a clearance output."""
    return names.parse(output).body


def _heuristic(problem: Problem, setup: SearchSetup, opts: WorstCaseOptions,
               gradient: np.ndarray) -> np.ndarray:
    """The paper's adverse corner (on the study's metric)."""
    box, ev = setup.box, setup.evaluator
    fraction = problem.uncertainty.aero_fraction
    if opts.objective != "window":
        return heuristic_theta(ev, box, fraction, gradient, opts.strapon,
                               opts.objective == "clearance_at_clear_m")
    theta = box.clip(box.nominal)
    others = [j for j, k in enumerate(box.kinds) if k != "aero"]
    theta[others] = np.where(gradient[others] > 0, box.lower[others],
                             np.where(gradient[others] < 0, box.upper[others], theta[others]))
    aero = [j for j, k in enumerate(box.kinds) if k == "aero"]
    if aero:
        aero_ev = make_evaluator(setup.model, ev.grid, [box.names[j] for j in aero],
                                 opts.search, backend=ev.backend or "vm")
        theta[aero] = heuristic_multipliers(aero_ev, problem.analysis.window, fraction,
                                            opts.strapon)
    return box.clip(theta)


def _sensitivity(accurate: Evaluator, setup: SearchSetup, theta: np.ndarray) -> Sensitivity:
    """The metric at ``theta`` and its derivative (active entry, tight tolerance)."""
    active, g = accurate.metric_gradient(setup.metric, theta)
    return Sensitivity(np.asarray(theta, dtype=float).copy(), active.value, active,
                       _strapon(active.output), g)


def _corner_points(box: UncertainBox, gradient: np.ndarray) -> tuple[np.ndarray, bool,
                                                                      tuple[str, ...]]:
    """All corners, or those of the 12 most influential entries (others nominal)."""
    var = np.flatnonzero(box.varying)
    if var.size <= MAX_CORNER_DIMENSION:
        return box.corners(), True, box.names
    influence = np.abs(gradient) * (box.upper - box.lower)
    keep = np.isin(np.arange(len(box)), var[np.argsort(-influence[var])[:MAX_CORNER_DIMENSION]])
    fixed = box.clip(box.nominal)
    sub = UncertainBox(box.names, np.where(keep, box.lower, fixed),
                       np.where(keep, box.upper, fixed), box.nominal, box.kinds)
    return sub.corners(), False, tuple(n for n, k in zip(box.names, keep, strict=True) if k)


def best_of(family: EntryFamily, points: np.ndarray, threads: int, progress: Progress,
            label: str, failed: float | None = None) -> tuple[float, np.ndarray]:
    """The least entry over ``points`` and the point (``failed``: the value of a point
    where the integrator fails, :meth:`EntryFamily.evaluate_many`; None: it raises)."""
    bar = progress.task(label, len(points))
    try:
        values = family.evaluate_many(points, threads, bar=bar, failed=failed).min(axis=1)
    finally:
        bar.close()
    k = int(np.argmin(values))
    return float(values[k]), points[k]


def _checks(setup: SearchSetup, opts: WorstCaseOptions, gradient: np.ndarray,
            progress: Progress, clock: dict[str, float]) -> tuple[PointCheck, PointCheck]:
    """Every corner (or those of the most influential entries) and a Latin hypercube."""
    box = setup.box
    tic = time.perf_counter()
    corners = PointCheck(None, None, 0)
    if opts.corners:
        pts, exhaustive, varied = _corner_points(box, gradient)
        v, th = best_of(setup.family, pts, opts.threads, progress, "corners")
        corners = PointCheck(v, th, len(pts), exhaustive, varied)
    clock["corners_s"] = time.perf_counter() - tic
    tic = time.perf_counter()
    samples = PointCheck(None, None, 0, seed=opts.seed)
    if opts.n_samples:
        pts = box.latin_hypercube(opts.n_samples, opts.seed)
        v, th = best_of(setup.family, pts, opts.threads, progress, "samples")
        samples = PointCheck(v, th, len(pts), seed=opts.seed)
    clock["samples_s"] = time.perf_counter() - tic
    return corners, samples


def _search(setup: SearchSetup, opts: WorstCaseOptions, theta_h: np.ndarray,
            checks: tuple[PointCheck, PointCheck], progress: Progress) -> SearchResult:
    """Multistart from the best corner and sample, heuristic, nominal, screens and a sample
    (the lowest first: the search stops early at the clearance's lower bound)."""
    box, family = setup.box, setup.family
    starts = [Start(check.theta, label) for label, check in
              sorted(zip(("best corner", "best sample"), checks, strict=True),
                     key=lambda lc: lc[1].value if lc[1].value is not None else np.inf)
              if check.theta is not None]
    starts += [Start(theta_h, "heuristic"), Start(box.clip(box.nominal), "nominal")]
    starts += screen_starts(family, box, box.clip(box.nominal), opts.n_screen_starts)
    starts += [Start(x, f"space-filling {i}") for i, x in
               enumerate(box.latin_hypercube(opts.n_lhs_starts, opts.seed + 1))]
    floor = overlap_floor(setup.evaluator) + FLOOR_TOLERANCE
    search = multistart(setup.nlp, family, box, starts, stop_below=floor, progress=progress)
    if search.all_failed and search.best.value > 0.0:
        raise NumericalFailure("worst case: IPOPT did not converge from any of the "
                               f"{len(search.starts)} starts ("
                               + ", ".join(sorted({r.status for r in search.starts})) + ")")
    return search


def _compare(best: float, v_heur: float, checks: tuple[PointCheck, PointCheck],
             tolerance: float) -> None:
    """NumericalFailure if the NLP is not as bad as the heuristic, a corner or a sample."""
    found = {"heuristic": v_heur, "best corner": checks[0].value, "best sample": checks[1].value}
    name, worst = min(((k, v) for k, v in found.items() if v is not None), key=lambda kv: kv[1])
    if best > worst + tolerance * max(1.0, abs(worst)):
        raise NumericalFailure(f"worst case: the NLP's {best:.7f} m is not as bad as the "
                               f"{name}'s {worst:.7f} m; not reported")


def _resimulate(p: np.ndarray, what: str, simulator: Simulator) -> Trajectory:
    try:
        return simulator(p)
    except IntegrationError as exc:
        raise NumericalFailure(f"re-simulation of the {what}: {exc}") from None


def _verify(setup: SearchSetup, search: SearchResult, tolerance: float,
            accurate: tuple[Simulation, Simulator]) -> tuple[Trajectory, MetricValue]:
    """The worst case re-simulated at tight tolerance, and its metric (must match the search)."""
    traj = _resimulate(setup.evaluator.p_of(search.best.theta), "worst case", accurate[1])
    verified = setup.metric.evaluate(traj)
    if abs(verified.value - search.best.value) > tolerance:
        raise NumericalFailure(f"worst case: accurate re-simulation gives {verified.value:.7f} m,"
                               f" the search {search.best.value:.7f} m (more than "
                               f"{tolerance:g} m apart): search tolerances inadequate")
    return traj, verified


def _cases(setup: SearchSetup, simulator: Simulator,
           points: dict[str, np.ndarray]) -> dict[str, tuple[Trajectory, HazardMetric]]:
    """Accurate runs of the named points and their hazard metric (reported values)."""
    hev = HazardEvaluator.of(setup.model, len(setup.evaluator.grid))
    out = {}
    for key, theta in points.items():
        traj = _resimulate(setup.evaluator.p_of(theta), f"{key} case", simulator)
        out[key] = (traj, hazard_metric(traj, hev))
    return out


def _margin(problem: Problem, setup: SearchSetup, opts: WorstCaseOptions,
            theta_h: np.ndarray, search: SearchResult, nominal: Trajectory,
            acc: tuple[Simulation, Simulator], progress: Progress):
    """The margin by continuation on the all-strap-on ``min_clearance_m`` family."""
    ev, box = setup.evaluator, setup.box
    same = opts.objective == "min_clearance_m" and opts.strapon is None
    if same:
        family, nlp = setup.family, setup.nlp
    else:
        family = hazard_family(ev, labels=clearance_labels(setup.model))
        nlp = build_worst_case_nlp(family.objective, box, family.q_table[0],
                                   ipopt_options=opts.ipopt)
    nominal_value = GridHazardMetric.of(setup.model).evaluate(nominal).value
    return margin_of(problem, ev, box, opts, (family, nlp, theta_h),
                     (nominal_value, search.best.theta, search if same else None), acc,
                     progress)


def run_worst_case(problem: Problem, options: WorstCaseOptions | None = None,
                   progress: Progress = SILENT) -> WorstCaseResult:
    """The whole study (see module); raises NumericalFailure instead of an unverified result."""
    opts = options or WorstCaseOptions()
    clock: dict[str, float] = {}
    tic = time.perf_counter()
    model = build_model(problem)
    compiled = use_compiled(problem.simulation.compiled if opts.compiled is None
                            else opts.compiled)
    done = compile_step(progress, "the worst-case evaluator", model,
                        _compiled_outputs(model, opts), compiled)
    setup = build_search(problem, opts, model)
    done()
    box, ev, model = setup.box, setup.evaluator, setup.model
    sim_acc = accurate_simulation(problem.simulation)
    try:
        acc = (sim_acc, make_simulator(model, sim_acc))
    except IntegrationError as exc:
        raise NumericalFailure(str(exc)) from None
    accurate = ev.with_settings(IntegratorSettings.accurate(problem.simulation))
    clock["build_s"] = time.perf_counter() - tic

    tic = time.perf_counter()
    sens_nom = _sensitivity(accurate, setup, box.nominal)
    theta_h = _heuristic(problem, setup, opts, sens_nom.gradient)
    v_heur = float(setup.family.evaluate(theta_h).min())
    clock["nominal_heuristic_s"] = time.perf_counter() - tic

    checks = _checks(setup, opts, sens_nom.gradient, progress, clock)
    tic = time.perf_counter()
    search = _search(setup, opts, theta_h, checks, progress)
    clock["nlp_s"] = time.perf_counter() - tic
    _compare(search.best.value, v_heur, checks, opts.compare_tolerance)

    tic = time.perf_counter()
    traj_w, verified = _verify(setup, search, opts.verify_tolerance, acc)
    cases = _cases(setup, acc[1], {"nominal": box.nominal, "heuristic": theta_h})
    cases["worst"] = (traj_w, hazard_metric(traj_w))
    sens_w = _sensitivity(accurate, setup, search.best.theta)
    clock["verify_s"] = time.perf_counter() - tic

    status, why = study_status(cases["nominal"][1], search, overlap_floor(ev), FLOOR_TOLERANCE)
    tic = time.perf_counter()
    earliest = (_earliest(setup, opts, sens_nom.gradient, theta_h, search, acc[1])
                if status in ("nominal_collides", "floor") else None)
    clock["contact_search_s"] = time.perf_counter() - tic

    tic = time.perf_counter()
    margin, margin_note = None, ""
    if opts.margin and "aero" in box.kinds:
        core = GridHazardMetric.of(model).evaluate(cases["nominal"][0]).value
        if status == "nominal_collides" and core > 0.0:
            margin_note = (f"none: {why}; the margin's continuation is on the clearance to the "
                           "core, positive at nominal, so it is not run")
        else:
            margin = _margin(problem, setup, opts, theta_h, search, cases["nominal"][0], acc,
                             progress)
            if margin.nominal_collides:
                margin_note = f"none: {why}"
    ends = margin_ends(margin, ev, acc[1]) if margin else ()
    clock["margin_s"] = time.perf_counter() - tic

    validity, warnings = case_checks(cases, ends, beta_limits(problem), search,
                                     overlap_floor(ev), FLOOR_TOLERANCE)
    warnings += [f"the margin's collision-free end (s = {e.step.s:.4g}) collides by the "
                 f"verdict of its re-simulation: {e.hazard.reason}"
                 for e in ends if e.key == "at_margin" and e.hazard is not None
                 and e.hazard.collision]
    return WorstCaseResult(
        problem_name=problem.name, fraction=problem.uncertainty.aero_fraction, box=box,
        metric=setup.metric, strapons=setup.strapons, nominal=cases["nominal"][0],
        heuristic=cases["heuristic"][0], worst=traj_w, theta_heuristic=theta_h,
        search=search, entry_labels=setup.family.labels, verified=verified,
        nominal_value=setup.metric.evaluate(cases["nominal"][0]),
        heuristic_value=setup.metric.evaluate(cases["heuristic"][0]), corners=checks[0],
        samples=checks[1], sensitivity_nominal=sens_nom, sensitivity_worst=sens_w,
        margin=margin, margin_ends=ends, search_settings=opts.search,
        verify_settings=IntegratorSettings.of(sim_acc), timings_s=MappingProxyType(clock),
        warnings=tuple(warnings), objective=opts.objective,
        hazard=MappingProxyType({k: h for k, (_, h) in cases.items()}),
        validity=MappingProxyType(validity), status=status, status_reason=why,
        earliest_contact=earliest, margin_note=margin_note)


def _earliest(setup: SearchSetup, opts: WorstCaseOptions, gradient: np.ndarray,
              theta_h: np.ndarray, search: SearchResult,
              simulator: Simulator) -> EarliestContact:
    """The second objective on the floor: the earliest first contact over the box, from the
    points the checks evaluated (the same corners and sample) and the three cases."""
    box = setup.box
    clouds = {}
    if opts.corners:
        clouds["corner"] = _corner_points(box, gradient)[0]
    if opts.n_samples:
        clouds["sample"] = box.latin_hypercube(opts.n_samples, opts.seed)
    named = {"nominal": box.clip(box.nominal), "heuristic": theta_h, "worst": search.best.theta}
    return earliest_contact(setup.evaluator, box, named, clouds, simulator, opts.threads,
                            opts.ipopt)

