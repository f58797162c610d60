"""The free-body slope at which the paper's separation turns into a collision.

The paper's verdict (collision-free, nominal and 25 % adverse) rests on its
free-body data (Figs. 3-4), which it does not print. This study asks how
steep the free-body yawing-moment slope dC_YMF/dbeta (and, separately, the
side-force slope dC_SF/dbeta) of the strap-ons may be before a strap-on hits
the core, with the interference recalibrated the paper's way at every slope
(the 1.2 deg column is always reproduced). Both strap-ons get the same slope
(they are nearly the same body).

Method: a sweep of the slope over ``options.*_range`` on runs of the model
(``runtime.simulate``), then bisection on the bracketing pair to
``options.tolerance``. The "adverse" case applies the paper's 25 % rule
(``model.aero.directions``, re-evaluated at each slope, since a part's
sign can change with the slope) with ``uncertainty.aero_fraction``.

How a slope is set: with the linear (or two-column) free-body form, it is
the ``free_body.<C>.slope`` parameter itself; with the analytic estimate,
the yawing-moment slope moves the nose centre of pressure
(dC_YMF/dbeta = -sum N (x - x_ref) / l); the side-force slope changes the
fin term's normal force (dC_SF/dbeta = -(N_nose + N_fins)), its centre moved
so that its moment, and so dC_YMF/dbeta, stays the same; the cross-flow term
(zero slope at beta = 0) is unchanged.

The metric is the hazard metric's ``min_clearance_m``
(:mod:`sepcasadi.runtime.hazard`): the minimum strap-on-to-core clearance
from the end of the spring stroke until the strap-on is clear, over all
strap-ons (:func:`clearance_metric`). The verdict of every run (collision
or not) is the hazard metric's one verdict
(:mod:`sepcasadi.runtime.verdict`), and a critical slope is where that
verdict changes between collision-free and collision (the sweep's change
nearest the default slope, bisected): with a failure-class contact between
the strap-ons it need not be where ``min_clearance_m`` crosses zero.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from sepcasadi.errors import IntegrationError, ProblemError
from sepcasadi.model.aero.calibration import sideslip_at_incidence
from sepcasadi.model.aero.directions import paper_adverse_directions
from sepcasadi.model.aero.forms import two_column_slopes
from sepcasadi.model.build import build_model
from sepcasadi.model.model import Model
from sepcasadi.problem.schema import Problem
from sepcasadi.runtime.hazard import HazardEvaluator, HazardMetric, hazard_metric
from sepcasadi.runtime.progress import SILENT, Progress
from sepcasadi.runtime.simulate import Trajectory, make_simulator

CASES = ("nominal", "adverse")
COEFFICIENTS = ("C_YM", "C_S")


@dataclass(frozen=True)
class CriticalSlopeOptions:
    """Sweep ranges [1/rad], number of sweep points, bisection tolerance [1/rad]."""

    yawing_moment_range: tuple[float, float] = (-12.0, 10.0)
    side_force_range: tuple[float, float] = (-6.0, 3.0)
    n_sweep: int = 12
    tolerance: float = 0.02


@dataclass(frozen=True)
class SlopeSweep:
    """One coefficient's sweep and the critical slopes found on it."""

    coefficient: str
    slopes: np.ndarray  # [1/rad]
    metric: dict[str, np.ndarray]  # case -> min clearance after release [m] (nan: failed)
    critical: dict[str, float | None]  # case -> slope where the verdict turns to collision
    default_slope: dict[str, float]  # strap-on -> slope of the problem's own data
    two_column_slope: dict[str, float]  # strap-on -> the earlier two-column fit's slope
    notes: tuple[str, ...] = ()
    collision: dict[str, tuple[bool | None, ...]] = field(default_factory=dict)  # case ->
    # the verdict's collision at each slope (None: the run failed)


@dataclass(frozen=True)
class CriticalSlopeResult:
    """Both sweeps, and the default data's verdict."""

    sweeps: dict[str, SlopeSweep]
    default_metric: dict[str, float]  # case -> metric of the problem as it stands
    default_runs: dict[str, Trajectory] = field(repr=False, default_factory=dict)
    free_body_form: str = ""
    default_hazard: dict[str, HazardMetric] = field(repr=False, default_factory=dict)  # case
    # -> the hazard metric and verdict of the problem as it stands


def clearance_metric(traj: Trajectory, evaluator: HazardEvaluator | None = None) -> float:
    """The hazard metric's ``min_clearance_m`` over all strap-ons [m]; negative: collision.

    ``evaluator`` (built once per model and grid) saves the hazard metric's build.
    """
    return hazard_metric(traj, evaluator).min_clearance_m


def _param(model: Model, strapon: str, entry: str) -> int:
    return model.params.index(f"strapons.{strapon}.aero.free_body.{entry}")


def current_slopes(model: Model, p: np.ndarray, problem: Problem) -> dict[str, dict[str, float]]:
    """dC_SF/dbeta and dC_YMF/dbeta at beta = 0 of each strap-on's data [1/rad]."""
    out = {}
    for s in model.strapon_names:
        aero = problem.strapons[s].aero
        if aero.free_body.form == "estimate":
            n_n, x_n = p[_param(model, s, "nose_normal_slope")], p[_param(model, s, "nose_cp_x")]
            n_f, x_f = p[_param(model, s, "fin_normal_slope")], p[_param(model, s, "fin_cp_x")]
            x_r = p[model.params.index(f"strapons.{s}.aero.moment_reference_x")]
            l_r = p[model.params.index(f"strapons.{s}.aero.reference_length")]
            out[s] = {"C_S": -(n_n + n_f), "C_YM": -(n_n * (x_n - x_r) + n_f * (x_f - x_r)) / l_r}
        elif aero.free_body.form in ("linear", "two_column_fit"):
            out[s] = {c: p[_param(model, s, f"{c}.slope")] for c in COEFFICIENTS}
        else:
            raise ProblemError(f"strapons.{s}.aero.free_body.form {aero.free_body.form!r}: the "
                             "critical-slope study needs the estimate or a linear form")
    return out


def with_slope(model: Model, p: np.ndarray, problem: Problem, coefficient: str,
               slope: float) -> np.ndarray:
    """Parameters with every strap-on's free-body ``coefficient`` slope set to ``slope``."""
    q = np.array(p, dtype=float)
    for s in model.strapon_names:
        if problem.strapons[s].aero.free_body.form != "estimate":
            q[_param(model, s, f"{coefficient}.slope")] = slope
            continue
        i_nn, i_xn = _param(model, s, "nose_normal_slope"), _param(model, s, "nose_cp_x")
        i_nf, i_xf = _param(model, s, "fin_normal_slope"), _param(model, s, "fin_cp_x")
        x_r = q[model.params.index(f"strapons.{s}.aero.moment_reference_x")]
        l_r = q[model.params.index(f"strapons.{s}.aero.reference_length")]
        n_n, n_f, x_f = q[i_nn], q[i_nf], q[i_xf]
        if coefficient == "C_YM":  # move the nose centre of pressure
            q[i_xn] = x_r + (-slope * l_r - n_f * (x_f - x_r)) / n_n
            continue
        # side force alone: the fin term takes the change, its moment kept
        n_f_new = -slope - n_n
        m_f = n_f * (x_f - x_r)
        if abs(n_f_new) < 1e-12 and abs(m_f) > 1e-12:
            raise ValueError("this side-force slope leaves the fins no force for their moment")
        q[i_nf] = n_f_new
        q[i_xf] = x_f if abs(n_f_new) < 1e-12 else x_r + m_f / n_f_new
    return q


def adverse_parameters(model: Model, p: np.ndarray, fraction: float) -> np.ndarray:
    """The paper's 25 % corner at ``p`` (C_A, undetermined by the text, stays nominal)."""
    q = np.array(p, dtype=float)
    for name, entry in paper_adverse_directions(model, q).items():
        q[model.params.index(name)] *= 1.0 + fraction * entry["direction"]
    return q


class _Runner:
    """Metric of one (coefficient, slope, case), runs reused by the integrator."""

    def __init__(self, problem: Problem, model: Model, options: CriticalSlopeOptions) -> None:
        self.problem, self.model, self.options = problem, model, options
        self.base = model.params.nominal()
        self.simulator = make_simulator(model, problem.simulation)
        self.notes: list[str] = []
        self.hazard = HazardEvaluator.of(model, problem.simulation.n_output)

    def params(self, coefficient: str | None, slope: float, case: str) -> np.ndarray:
        p = self.base if coefficient is None else with_slope(
            self.model, self.base, self.problem, coefficient, slope)
        if case == "adverse":
            p = adverse_parameters(self.model, p, self.problem.uncertainty.aero_fraction)
        return p

    def run(self, p: np.ndarray) -> Trajectory:
        return self.simulator(p)

    def hazard_at(self, coefficient: str, slope: float, case: str) -> HazardMetric | None:
        """The hazard metric (and verdict) of one run; None if the run fails (noted)."""
        try:
            traj = self.run(self.params(coefficient, slope, case))
        except IntegrationError as exc:
            self.notes.append(f"{coefficient} slope {slope:.3f}/rad, {case}: {exc}")
            return None
        return hazard_metric(traj, self.hazard)

    def metric(self, coefficient: str, slope: float, case: str) -> float:
        h = self.hazard_at(coefficient, slope, case)
        return float("nan") if h is None else h.min_clearance_m


def _bisect(runner: _Runner, coefficient: str, case: str, lo: float, hi: float,
            hit_lo: bool) -> float | None:
    """Slope in [lo, hi] where the verdict changes (None if a run fails)."""
    while hi - lo > runner.options.tolerance:
        mid = 0.5 * (lo + hi)
        h = runner.hazard_at(coefficient, mid, case)
        if h is None:
            return None
        if h.collision == hit_lo:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def _crossing(runner: _Runner, coefficient: str, case: str, slopes: np.ndarray,
              hit: list[bool | None], default: float) -> float | None:
    """The change of verdict along the sweep nearest the default slope, bisected."""
    pairs = [k for k in range(len(slopes) - 1)
             if hit[k] is not None and hit[k + 1] is not None and hit[k] != hit[k + 1]]
    if not pairs:
        return None
    k = min(pairs, key=lambda j: abs(0.5 * (slopes[j] + slopes[j + 1]) - default))
    return _bisect(runner, coefficient, case, slopes[k], slopes[k + 1], bool(hit[k]))


def _sweep(runner: _Runner, coefficient: str, span: tuple[float, float],
           progress: Progress) -> SlopeSweep:
    slopes = np.linspace(span[0], span[1], runner.options.n_sweep)
    default = current_slopes(runner.model, runner.base, runner.problem)
    bar = progress.task(f"critical slope {coefficient}", 2 * len(slopes))
    metric, critical, collision = {}, {}, {}
    for case in CASES:
        runs = []
        for b in slopes:
            runs.append(runner.hazard_at(coefficient, float(b), case))
            bar.update()
        metric[case] = np.array([np.nan if h is None else h.min_clearance_m for h in runs])
        collision[case] = tuple(None if h is None else h.collision for h in runs)
        mean_default = float(np.mean([d[coefficient] for d in default.values()]))
        critical[case] = _crossing(runner, coefficient, case, slopes, list(collision[case]),
                                   mean_default)
    bar.close()
    problem = runner.problem
    two_column = {}
    for s in runner.model.strapon_names:
        aero = problem.strapons[s].aero
        if len(aero.tests) == 2:
            two_column[s] = float(two_column_slopes(
                aero, lambda inc, s=s: sideslip_at_incidence(problem, s, inc))[coefficient])
    return SlopeSweep(coefficient, slopes, metric, critical,
                      {s: float(d[coefficient]) for s, d in default.items()}, two_column,
                      collision=collision)


def run_critical_slope(problem: Problem, options: CriticalSlopeOptions | None = None,
                       progress: Progress = SILENT) -> CriticalSlopeResult:
    """Sweep and bisect both free-body slopes; the default data's own verdict beside."""
    if not problem.forces.aero:
        raise ProblemError("forces.aero: the critical-slope study needs forces.aero: true")
    options = options or CriticalSlopeOptions()
    model = build_model(problem)
    runner = _Runner(problem, model, options)
    runs, default_metric, default_hazard = {}, {}, {}
    for case in CASES:
        traj = runner.run(runner.params(None, 0.0, case))
        runs[case] = traj
        default_hazard[case] = hazard_metric(traj, runner.hazard)
        default_metric[case] = default_hazard[case].min_clearance_m
    sweeps = {}
    for coefficient, span in (("C_YM", options.yawing_moment_range),
                              ("C_S", options.side_force_range)):
        runner.notes.clear()
        sweep = _sweep(runner, coefficient, span, progress)
        sweeps[coefficient] = SlopeSweep(**{**sweep.__dict__, "notes": tuple(runner.notes)})
    forms = {problem.strapons[s].aero.free_body.form for s in model.strapon_names}
    return CriticalSlopeResult(sweeps, default_metric, runs, "/".join(sorted(forms)),
                               default_hazard)
