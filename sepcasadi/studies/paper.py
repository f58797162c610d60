"""The paper's two studies: nominal separation (Figs. 6-8) and the adverse case (Figs. 9-11).

The adverse case is the paper's "worse combination": every aerodynamic
multiplier moved by ``uncertainty.aero_fraction`` (25 % in the paper) in its
adverse direction (:mod:`sepcasadi.studies.heuristic`): the paper's rule
(the sign of each part at the start of the run) where the text determines
one, else the AD sign of the strap-on's hazard metric; where the two
readings disagree the result says so. The equivalents of the paper's
Figs. 3-5 (free-body coefficients, zero-gap model against the Table 1
tests) come with it. Works for any number
and names of strap-ons. Returns a frozen :class:`PaperResult` and writes
nothing; :mod:`sepcasadi.report.paper` writes the figures and files.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from sepcasadi import names
from sepcasadi.errors import ProblemError
from sepcasadi.model.aero.curves import AeroCurves, aero_curves
from sepcasadi.model.aero.directions import compare_directions, paper_adverse_directions
from sepcasadi.model.build import build_model
from sepcasadi.model.model import aero_multiplier_names
from sepcasadi.problem.aero import strapons_reading
from sepcasadi.problem.schema import Problem
from sepcasadi.runtime.evaluator import make_evaluator
from sepcasadi.runtime.hazard import HazardEvaluator, HazardMetric, hazard_metric
from sepcasadi.runtime.hazard_grid import GridHazardMetric
from sepcasadi.runtime.metrics import (
    beta_validity_warnings,
    clearance_summary,
    window_indices,
    window_metric,
)
from sepcasadi.runtime.progress import SILENT, Progress
from sepcasadi.runtime.settings import IntegratorSettings
from sepcasadi.runtime.simulate import Trajectory, output_grid, simulate
from sepcasadi.studies.assumptions import Ledger, corner_multipliers, run_ledger
from sepcasadi.studies.heuristic import HeuristicCase, heuristic_case
from sepcasadi.studies.nominal import beta_limits

NOMINAL = "nominal"
ADVERSE = "adverse"  # key of the adverse case in ``PaperResult.hazard``


def adverse_label(fraction: float) -> str:
    """Display label of the adverse case, e.g. ``25 % adverse``."""
    return f"{100.0 * fraction:g} % adverse"


@dataclass(frozen=True)
class PaperOptions:
    """Settings of the paper study.

    ``fraction`` overrides ``uncertainty.aero_fraction``; ``ledger`` runs the
    assumption ledger (:mod:`sepcasadi.studies.assumptions`; a few seconds).
    """

    fraction: float | None = None
    ledger: bool = True


@dataclass(frozen=True)
class PaperResult:
    """Both runs, the heuristic corner and the clearance metric of each."""

    problem: Problem
    fraction: float  # the aero fraction of the adverse case
    nominal: Trajectory
    adverse: Trajectory
    case: HeuristicCase
    window_s: tuple[float, float]
    window_min_clearance_m: Mapping[str, Mapping[str, float]]  # case -> strap-on -> min in window
    hazard: Mapping[str, HazardMetric]  # case -> the headline metric of its run
    clearance: Mapping[str, Mapping[str, Any]]  # case -> whole-run minima (clearance_summary)
    findings: Mapping[str, Any]
    warnings: tuple[str, ...]
    directions: tuple[Mapping[str, Any], ...] = ()  # paper rule against AD sign, per multiplier
    aero: AeroCurves | None = None  # Figs. 3-5 numbers and the Table 1 check
    reading: str = ""  # which reading of the paper's free-body figures (aero_reading)
    ledger: Ledger | None = None  # the assumption ledger (None: not run)

    @property
    def label(self) -> str:
        """Display label of the adverse case."""
        return adverse_label(self.fraction)

    @property
    def metric(self) -> dict[str, dict[str, float]]:
        """Case -> strap-on -> the headline hazard metric, ``min_clearance_m`` [m]."""
        return {case: {b.name: b.min_clearance_m for b in h.bodies}
                for case, h in self.hazard.items()}


def strapon_window_metric(traj: Trajectory, window: tuple[float, float]) -> dict[str, float]:
    """Each strap-on's minimum clearance over the output times inside ``window`` [m]."""
    return {n: window_metric(traj.model, window, [n]).evaluate(traj).value
            for n in traj.model.strapon_names}


def _check(problem: Problem) -> None:
    if not problem.forces.aero:
        raise ProblemError("forces.aero: the heuristic moves the aerodynamic coefficients, "
                           "so it needs forces.aero: true")
    if not any(s.aero is not None for s in problem.strapons.values()):
        raise ProblemError("strapons: the heuristic needs at least one strap-on with an "
                           "aero section")


def run_paper_study(problem: Problem, options: PaperOptions | None = None,
                    progress: Progress = SILENT) -> PaperResult:
    """Nominal run, the heuristic corner from AD signs, and the adverse run.

    Raises ProblemError (naming the key) when the problem has no
    aerodynamics to move.
    """
    _check(problem)
    options = options or PaperOptions()
    fraction = problem.uncertainty.aero_fraction
    if options.fraction is not None:
        fraction = float(options.fraction)
    bar = progress.task("heuristic: model, gradients, two runs, assumption ledger", total=4)
    try:
        model = build_model(problem)
        window = problem.analysis.window or (0.0, problem.simulation.t_final)
        ev = make_evaluator(model, output_grid(problem.simulation),
                            aero_multiplier_names(model),
                            IntegratorSettings.of(problem.simulation))
        bar.update(1)
        paper = paper_adverse_directions(model, ev.base_p)
        case = heuristic_case(ev, window, fraction,
                              metric_of=lambda s: GridHazardMetric.of(model, [s]),
                              paper={n: e["direction"] for n, e in paper.items()})
        directions = compare_directions(paper, dict(zip(case.names, case.gradient,
                                                        strict=True)))
        bar.update(1)
        runs = {NOMINAL: simulate(model, ev.base_p, problem.simulation),
                ADVERSE: simulate(model, ev.p_of(case.multipliers), problem.simulation)}
        bar.update(1)
        hev = HazardEvaluator.of(model, len(runs[NOMINAL].t))
        hazard = {k: hazard_metric(t, hev) for k, t in runs.items()}
        ledger = (run_ledger(problem, model, corner_multipliers(case.names, case.multipliers),
                             hazard) if options.ledger else None)
        bar.update(1)
    finally:
        bar.close()
    reading = reading_of(problem)
    return PaperResult(
        problem=problem, fraction=fraction, nominal=runs[NOMINAL], adverse=runs[ADVERSE],
        case=case, window_s=tuple(window),
        window_min_clearance_m={k: strapon_window_metric(t, window) for k, t in runs.items()},
        hazard=hazard,
        clearance={k: clearance_summary(t) for k, t in runs.items()},
        findings={**findings_of(runs[NOMINAL], runs[ADVERSE], window, hazard),
                  **reading_findings(problem, reading)},
        warnings=_warnings(problem, runs, hazard, adverse_label(fraction)),
        directions=tuple(directions), aero=aero_curves(problem), reading=reading,
        ledger=ledger)


def reading_of(problem: Problem) -> str:
    """Name of the reading of the paper's free-body figures the problem takes."""
    return strapons_reading(problem.strapons)


def reading_findings(problem: Problem, reading: str) -> dict[str, Any]:
    """The reading used, and whether Table 1's check column is still a check.

    With ``two_column_fit`` (the inferred reading) every column is fitted:
    the paper's Fig. 5 comparison is then reproduced by construction, not a
    test of the model.
    """
    fitted = any(s.aero is not None and s.aero.free_body.form == "two_column_fit"
                 for s in problem.strapons.values())
    return {"aero_reading": reading,
            "table1_check_independent": not fitted,
            "table1_check_note": (
                "the inferred reading fits both Table 1 columns: the 4 deg comparison "
                "(the paper's Fig. 5) is reproduced by construction, not an independent check"
                if fitted else
                "the 1.2 deg column calibrates the interference; the other column is an "
                "independent check of the model")}


def _warnings(problem: Problem, runs: Mapping[str, Trajectory],
              hazard: Mapping[str, HazardMetric], label: str) -> tuple[str, ...]:
    """Hazard-metric and aero-validity warnings of both runs, the adverse ones labelled."""
    limits = beta_limits(problem)
    out = []
    for key, prefix in ((NOMINAL, ""), (ADVERSE, f"{label}: ")):
        own = [*hazard[key].warnings, *beta_validity_warnings(runs[key], limits)]
        out += [prefix + w for w in own]
    return tuple(out)


def _mean_gaps(traj: Trajectory, window: tuple[float, float]) -> dict[str, float]:
    inside = list(window_indices(traj.t, window))
    return {n: float(np.mean(traj[names.output(n, "gap_cg")][inside]))
            for n in traj.model.strapon_names}


def findings_of(nominal: Trajectory, adverse: Trajectory, window: tuple[float, float],
                hazard: Mapping[str, HazardMetric] | None = None) -> dict[str, Any]:
    """The paper's conclusions, checked on the runs, for any strap-on names.

    The "gap builds up more slowly" findings compare the lateral gap at the
    strap-on CG averaged over the analysis window (the build-up of Figs. 6,
    9): ``slowest_gap_build_up`` names the strap-on with the smallest mean gap
    in the nominal run, ``slower_under_adverse`` says per strap-on whether
    the adverse case slows it further. With strap-ons named as in the paper
    (``windward``, ``leeward``) the paper's two statements are added as well.
    """
    hazard = hazard or {NOMINAL: hazard_metric(nominal), ADVERSE: hazard_metric(adverse)}
    nom, adv = _mean_gaps(nominal, window), _mean_gaps(adverse, window)
    out: dict[str, Any] = {
        "nominal_collision_free": not hazard[NOMINAL].collision,
        "adverse_collision_free": not hazard[ADVERSE].collision,
        "slowest_gap_build_up": min(nom, key=nom.__getitem__),
        "slower_under_adverse": {n: adv[n] < nom[n] for n in nom},
    }
    if {"windward", "leeward"} <= set(nom):
        out["windward_slower_than_leeward_nominal"] = nom["windward"] < nom["leeward"]
        out["windward_slower_under_adverse"] = adv["windward"] < nom["windward"]
    return out


def findings(study: PaperResult) -> Mapping[str, Any]:
    """The findings of a study (see :func:`findings_of`)."""
    return study.findings
