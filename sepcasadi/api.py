"""The Python API: what a notebook needs, in a few functions.

Load a problem (with overrides as a dict), build the model, simulate, get the
time histories as a pandas DataFrame, plot onto your own Axes
(:mod:`sepcasadi.report.figures`, every function returns its Figure), get the
hazard metric (the one verdict's clearance) and its gradient with respect to
named parameters, and run a study for its frozen result object. ``import sepcasadi`` exposes these
names lazily, so importing the package loads neither CasADi nor matplotlib.

Example (the README's "Python API" section runs it)::

    import sepcasadi as sc
    problem = sc.load_problem("problems/paper_4deg.yaml", {"core.mass": 18000.0})
    traj = sc.simulate(problem)
    df = sc.trajectory_frame(traj)
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from sepcasadi.errors import ProblemError
from sepcasadi.model.build import build_model
from sepcasadi.model.model import Model
from sepcasadi.problem import loader
from sepcasadi.problem.schema import Problem
from sepcasadi.runtime.evaluator import make_evaluator
from sepcasadi.runtime.hazard import hazard_metric
from sepcasadi.runtime.hazard_grid import GridHazardMetric
from sepcasadi.runtime.metrics import window_metric
from sepcasadi.runtime.settings import IntegratorSettings
from sepcasadi.runtime.simulate import Trajectory, output_grid
from sepcasadi.runtime.simulate import simulate as _simulate
from sepcasadi.studies.nominal import parameter_vector

if TYPE_CHECKING:
    import pandas

__all__ = ["ClearanceGradient", "build_model", "clearance_gradient", "load_problem",
           "simulate", "trajectory_frame"]


def load_problem(path: str | Path, overrides: Mapping[str, Any] | None = None) -> Problem:
    """Load and validate a problem file, with ``overrides`` as ``{dotted key: value}``.

    The keys are those of the command line's ``--set`` (``"core.mass"``,
    ``"strapons.windward.springs.0.stiffness"``, ``"forces.aero"``); values
    are numbers, booleans, strings or lists. Raises ProblemError (one line
    naming the file and key) on bad input.
    """
    items = [f"{key}={json.dumps(value, default=_plain)}"
             for key, value in (overrides or {}).items()]
    return loader.load_problem(path, items)


def _plain(value: Any) -> Any:
    """numpy arrays and scalars as lists and numbers (for JSON)."""
    if hasattr(value, "tolist"):
        return value.tolist()
    raise TypeError(f"cannot use {type(value).__name__} as a problem-file value")


def simulate(problem: Problem, model: Model | None = None,
             parameters: Mapping[str, float] | None = None) -> Trajectory:
    """One run of ``problem`` (its model built unless given).

    ``parameters`` replaces model-parameter values by name
    (``model.params.names``); the others keep the problem's values.
    """
    model = build_model(problem) if model is None else model
    return _simulate(model, parameter_vector(model, parameters or {}), problem.simulation)


def trajectory_frame(traj: Trajectory) -> pandas.DataFrame:
    """Time histories as a DataFrame: index ``t`` [s], one column per state and output.

    Units are in ``frame.attrs["units"]`` (column -> unit). Needs pandas
    (``pip install "sepcasadi[api]"``).
    """
    try:
        import pandas as pd
    except ImportError:
        raise ImportError('trajectory_frame needs pandas: pip install "sepcasadi[api]"') \
            from None
    columns = list(traj.model.states.names) + list(traj.model.output_table.names)
    units = list(traj.model.states.units) + list(traj.model.output_table.units)
    frame = pd.DataFrame(dict(zip(columns, [*traj.x.T, *traj.y.T], strict=True)),
                         index=pd.Index(traj.t, name="t"))
    frame.attrs["units"] = dict(zip(columns, units, strict=True))
    return frame


@dataclass(frozen=True)
class ClearanceGradient:
    """The hazard metric, where it is attained, and its gradient in named parameters.

    ``value`` [m] is the headline hazard metric (``min_clearance_m`` of
    ``simulate``'s summary, refined between samples); ``grid_value`` [m] the
    minimum of its sampled form, whose active entry the gradient
    differentiates (``0 <= grid_value - value <= max|c''| dt^2 / 8``,
    :mod:`sepcasadi.runtime.hazard_grid`); ``window_min_clearance_m`` [m] the
    minimum over ``analysis.window`` (a gap build-up measure, not the hazard).
    """

    value: float  # [m]
    gradient: Mapping[str, float]  # parameter name -> d(metric)/d(parameter) [m per unit]
    output: str  # the clearance output attaining the metric (e.g. windward.clearance.core)
    t_s: float  # the time it is attained [s]
    grid_value: float  # [m]
    window_min_clearance_m: float  # [m]
    collision: bool  # the one verdict's collision (runtime.verdict)
    verdict: str  # clear, collision or below_requirement


def _check_names(model: Model, parameters: Sequence[str], strapon: str | None) -> None:
    unknown = [n for n in parameters if n not in model.params.names]
    if unknown:
        raise ProblemError(f"{unknown[0]}: no model parameter of that name")
    if strapon is not None and strapon not in model.strapon_names:
        raise ProblemError(f"no strap-on named {strapon!r} (have "
                           f"{', '.join(model.strapon_names)})")


def clearance_gradient(problem: Problem, parameters: Sequence[str],
                       strapon: str | None = None,
                       model: Model | None = None) -> ClearanceGradient:
    """The hazard metric at the problem's values and its AD gradient.

    The metric is the hazard metric (each strap-on's minimum clearance to the
    core from the end of its spring stroke until it is clear;
    :mod:`sepcasadi.runtime.hazard`) of ``strapon``, or the smallest over
    all strap-ons; the gradient is that of the active entry of its sampled
    form, through the integrator's sensitivities
    (:class:`sepcasadi.runtime.evaluator.Evaluator`). ``parameters`` are
    model-parameter names (``model.params.names``).
    """
    model = build_model(problem) if model is None else model
    _check_names(model, parameters, strapon)
    sim = problem.simulation
    chosen = None if strapon is None else [strapon]
    ev = make_evaluator(model, output_grid(sim), list(parameters), IntegratorSettings.of(sim))
    active, grad = ev.metric_gradient(GridHazardMetric.of(model, chosen), ev.nominal)
    traj = _simulate(model, model.params.nominal(), sim)
    hazard = hazard_metric(traj)
    head = hazard if strapon is None else hazard.body(strapon)
    window = window_metric(model, problem.analysis.window, chosen).evaluate(traj)
    return ClearanceGradient(
        head.min_clearance_m, dict(zip(parameters, map(float, grad), strict=True)),
        active.output, head.t_min_clearance_s if strapon else min(
            hazard.bodies, key=lambda b: b.min_clearance_m).t_min_clearance_s,
        active.value, window.value, head.collision, head.verdict)
