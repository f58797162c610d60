"""The batch path's accuracy, measured: a subset of samples re-run the accurate way.

The batch runner (:mod:`sepcasadi.studies.monte_carlo_batch`) integrates at
looser tolerances, on compiled code, with only the metric's outputs. The
first ``k`` samples of a run are integrated again by
:func:`~sepcasadi.runtime.simulate.simulate` with the problem's own
``simulation`` settings on a :data:`DENSE` times finer output grid and
assessed by :func:`~sepcasadi.runtime.hazard.hazard_metric`. Over the
samples both sides integrate (``n_compared``): the largest per-strap-on
differences of the minimum clearance, its time and the first contact's time
(where both report one), the collision flags that differ (a failure-class
contact on one side only is one), and the classes that differ (one verdict,
:func:`~sepcasadi.studies.monte_carlo_verdict.judge` on both sides): each
sample's ``failure_class`` and each pair contact's class (a contact on one
side only is one); a sample failing on one side only is a
``failed_mismatches``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sepcasadi.errors import IntegrationError
from sepcasadi.problem.schema import Simulation
from sepcasadi.runtime.hazard import HazardEvaluator, HazardMetric, hazard_metric
from sepcasadi.runtime.simulate import make_simulator, output_grid
from sepcasadi.studies.monte_carlo_eval import ARRAYS, ChunkResult, SampleEvaluator, metric_arrays
from sepcasadi.studies.monte_carlo_verdict import ChunkVerdict, judge, strapon_pairs

#: The accuracy a batch sample's clearance must keep against the accurate re-run [m].
TOLERANCE_M = 1e-3
#: The re-run's output grid is this many times finer than the problem's (see module).
DENSE = 5


@dataclass(frozen=True)
class AccuracyCheck:
    """Batch against accurate re-runs on ``n`` samples."""

    n: int
    max_clearance_diff_m: float  # NaN: nothing compared
    max_time_diff_s: float
    # max_clearance_diff_m <= TOLERANCE_M, no flag or class differs, no sample fails on
    # one side only
    within_tolerance: bool
    collision_flag_mismatches: int = 0
    reference_output_interval_s: float | None = None
    max_contact_time_diff_s: float | None = None  # None: no strap-on in contact on both sides
    n_compared: int = 0  # samples both sides integrated
    failed_mismatches: int = 0  # samples failed on one side only
    failure_class_mismatches: int = 0  # samples whose failure_class differs
    contact_class_mismatches: int = 0  # pair and core contacts whose class differs

    def as_summary(self) -> dict:
        """The summary.json entry."""
        return {"samples": self.n, "n_compared": self.n_compared,
                "max_clearance_diff_m": self.max_clearance_diff_m,
                "max_t_min_clearance_diff_s": self.max_time_diff_s,
                "max_contact_time_diff_s": self.max_contact_time_diff_s,
                "collision_flag_mismatches": self.collision_flag_mismatches,
                "failed_mismatches": self.failed_mismatches,
                "failure_class_mismatches": self.failure_class_mismatches,
                "contact_class_mismatches": self.contact_class_mismatches,
                "reference_output_interval_s": self.reference_output_interval_s,
                "tolerance_m": TOLERANCE_M, "within_tolerance": self.within_tolerance}


def reference_simulation(sim: Simulation) -> Simulation:
    """The problem's settings on an output grid :data:`DENSE` times finer."""
    return sim.model_copy(update={"n_output": (sim.n_output - 1) * DENSE + 1})


def accurate_clearances(ev: SampleEvaluator, values: np.ndarray) -> dict[str, np.ndarray]:
    """Per sample the chunk arrays (:data:`~sepcasadi.studies.monte_carlo_eval.ARRAYS`)
    the accurate way, and ``failed`` (bool per sample).

    NaN (and False) where the integration fails.
    """
    sim = reference_simulation(ev.problem.simulation)
    run = make_simulator(ev.model, sim)
    hz = HazardEvaluator.of(ev.model, len(output_grid(sim)))
    metrics: list[HazardMetric | None] = []
    for row in values:
        p = ev.model.params.nominal()
        p[list(ev.plan.indices)] = row
        try:
            metrics.append(hazard_metric(run(p), hz))
        except IntegrationError:
            metrics.append(None)
    return {**metric_arrays(metrics, ev.model, ev.requirement_m),
            "failed": np.array([h is None for h in metrics], dtype=bool)}


def _worst(d: np.ndarray) -> float:
    return float(np.nanmax(d)) if np.isfinite(d).any() else float("nan")


def accuracy_check(ev: SampleEvaluator, chunk: ChunkResult, k: int) -> AccuracyCheck | None:
    """Re-run the first ``k`` samples of ``chunk`` accurately (None if ``k`` < 1)."""
    k = min(k, len(chunk.index))
    if k < 1:
        return None
    ref = accurate_clearances(ev, chunk.values[:k])
    c, t, tc = (ref[key] for key in ("clearance", "t_clearance", "t_contact"))
    ok_ref = ~ref["failed"]
    ok_run = np.array([f is None for f in chunk.failed[:k]], dtype=bool)
    both = ok_ref & ok_run
    worst_c = _worst(np.abs(c - chunk.clearance[:k])[both])
    worst_t = _worst(np.abs(t - chunk.t_clearance[:k])[both])
    contact = _worst(np.abs(tc - chunk.t_contact[:k])[both])  # NaN unless both have one
    failed = int((ok_ref != ok_run).sum())
    mine = _verdict(ev, {key: getattr(chunk, key)[:k] for key in ARRAYS}, ~ok_run)
    theirs = _verdict(ev, ref, ref["failed"])
    flags = int((mine.collision != theirs.collision)[both].sum())
    classes = int((mine.failure_class != theirs.failure_class)[both].sum())
    core = np.isfinite(chunk.t_core_contact[:k]) != np.isfinite(ref["t_core_contact"])
    contacts = int((mine.pair_class != theirs.pair_class)[both].sum() + core[both].sum())
    sim = reference_simulation(ev.problem.simulation)
    return AccuracyCheck(
        k, worst_c, worst_t,
        bool(worst_c <= TOLERANCE_M and flags == 0 and failed == 0 and classes == 0
             and contacts == 0),
        flags, sim.t_final / (sim.n_output - 1),
        None if np.isnan(contact) else contact, int(both.sum()), failed, classes, contacts)


def _verdict(ev: SampleEvaluator, a: dict[str, np.ndarray], failed: np.ndarray) -> ChunkVerdict:
    return judge(a["t_core_contact"], a["t_pair_contact"], a["t_clear"], a["clearance"], failed,
                 strapon_pairs(ev.model), ev.model.strapon_names, ev.model.rules,
                 ev.requirement_m)
