"""Evaluate chunks of dispersed samples: one runner per process, the hazard metric per sample.

A :class:`SampleEvaluator` is built once per process (in the command's own
process, or once per Dask worker by the plugin of
:mod:`sepcasadi.studies.monte_carlo_dask`) and then runs chunks
``start .. stop-1`` of samples: it draws them
(:mod:`sepcasadi.studies.dispersion`), integrates each through its
:class:`~sepcasadi.studies.monte_carlo_batch.BatchRunner` and keeps the
hazard metric (:mod:`sepcasadi.runtime.hazard`) per strap-on: minimum
clearance, its time and parts, first contact time, collision. A sample
whose integration fails is kept, flagged ``failed`` with its message, and
counted as a collision by the statistics (unknown clearance is not assumed
safe).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sepcasadi.errors import IntegrationError
from sepcasadi.model.build import build_model
from sepcasadi.model.model import Model
from sepcasadi.problem.schema import Problem
from sepcasadi.runtime.hazard import HazardMetric
from sepcasadi.studies.dispersion import DispersionPlan, dispersion_plan
from sepcasadi.studies.monte_carlo_batch import BATCH_SETTINGS, BatchRunner, batch_runner
from sepcasadi.studies.monte_carlo_fast import FastRunner, fast_runner


@dataclass(frozen=True)
class ChunkResult:
    """Per-sample results of one chunk (rows in sample order); NaN where failed.

    ``log_weight`` is each sample's log likelihood ratio (0 for plain
    sampling; importance sampling, :mod:`sepcasadi.studies.monte_carlo_rare`).
    """

    index: np.ndarray  # (m,) sample numbers
    values: np.ndarray  # (m, n_names) dispersed parameter values
    clearance: np.ndarray  # (m, n_strapons) min_clearance_m
    t_clearance: np.ndarray  # (m, n_strapons) t_min_clearance_s
    t_contact: np.ndarray  # (m, n_strapons) t_first_contact_s (NaN: none)
    collision: np.ndarray  # (m, n_strapons) bool
    parts: tuple[tuple[str, ...], ...]  # per sample, per strap-on "strapon part/core part"
    failed: tuple[str | None, ...]  # per sample: None, or the integrator's message
    log_weight: np.ndarray  # (m,)


def _rows(metrics: list[HazardMetric | None], ns: int) -> dict[str, np.ndarray]:
    m = len(metrics)
    out = {k: np.full((m, ns), np.nan) for k in ("clearance", "t_clearance", "t_contact")}
    out["collision"] = np.zeros((m, ns), dtype=bool)
    for r, h in enumerate(metrics):
        if h is None:
            continue
        for j, b in enumerate(h.bodies):
            out["clearance"][r, j] = b.min_clearance_m
            out["t_clearance"][r, j] = b.t_min_clearance_s
            out["t_contact"][r, j] = np.nan if b.t_first_contact_s is None else b.t_first_contact_s
            out["collision"][r, j] = b.collision
    return out


@dataclass(frozen=True)
class SampleEvaluator:
    """Model, runner and dispersion plan of one process."""

    model: Model
    plan: DispersionPlan
    problem: Problem
    runner: BatchRunner | FastRunner
    fallback: BatchRunner | None = None  # rk4: for the samples it cannot take (FastRunner.redo)

    def evaluate(self, index: np.ndarray, values: np.ndarray,
                 log_weight: np.ndarray | None = None) -> ChunkResult:
        """The hazard metric of the samples ``values`` (rows) numbered ``index``."""
        lw = np.zeros(len(index)) if log_weight is None else log_weight
        if not isinstance(self.runner, FastRunner):
            return self._one_by_one(self.runner, np.asarray(index), values, lw)
        base = self.model.params.nominal()
        P = np.tile(base, (len(index), 1))
        P[:, list(self.plan.indices)] = values
        r = self.runner.chunk(P)  # the whole chunk in one go
        out = ChunkResult(index=np.asarray(index), values=values, clearance=r.clearance,
                          t_clearance=r.t_clearance, t_contact=r.t_contact,
                          collision=r.collision, parts=r.parts, failed=r.failed, log_weight=lw)
        redo = np.flatnonzero(self.runner.redo(r))
        if not redo.size or self.fallback is None:
            return out
        slow = self._one_by_one(self.fallback, out.index[redo], values[redo], lw[redo])
        arrays = {k: getattr(out, k).copy() for k in ("clearance", "t_clearance", "t_contact",
                                                     "collision")}
        parts, failed = list(out.parts), list(out.failed)
        for j, row in enumerate(redo):
            for k, v in arrays.items():
                v[row] = getattr(slow, k)[j]
            parts[row], failed[row] = slow.parts[j], slow.failed[j]
        return ChunkResult(index=out.index, values=values, parts=tuple(parts),
                           failed=tuple(failed), log_weight=lw, **arrays)

    def _one_by_one(self, runner: BatchRunner, index: np.ndarray, values: np.ndarray,
                    lw: np.ndarray) -> ChunkResult:
        base = self.model.params.nominal()
        metrics: list[HazardMetric | None] = []
        failed: list[str | None] = []
        for row in range(len(index)):
            p = base.copy()
            p[list(self.plan.indices)] = values[row]
            try:
                metrics.append(runner.metric(p))
                failed.append(None)
            except IntegrationError as exc:
                metrics.append(None)
                failed.append(str(exc))
        ns = len(self.model.strapon_names)
        parts = tuple(tuple("/".join(b.parts) for b in h.bodies) if h else ("",) * ns
                      for h in metrics)
        return ChunkResult(index=index, values=values, parts=parts,
                           failed=tuple(failed), log_weight=lw, **_rows(metrics, ns))

    def run_chunk(self, seed: int, start: int, stop: int,
                  shift: np.ndarray | None = None) -> ChunkResult:
        """Draw and evaluate samples ``start .. stop-1``.

        ``shift``: importance sampling, draws from the standard-normal space
        shifted by ``shift`` (:meth:`DispersionPlan.shifted_samples`).
        """
        if shift is None:
            return self.evaluate(np.arange(start, stop), self.plan.samples(seed, start, stop))
        values, log_w = self.plan.shifted_samples(seed, start, stop, shift)
        return self.evaluate(np.arange(start, stop), values, log_w)


def sample_evaluator(problem: Problem, source: str = "problem", backend: str = "auto",
                     settings=BATCH_SETTINGS, model: Model | None = None,
                     threads: int = 1) -> SampleEvaluator:
    """Build the model (unless given), the runner and the plan once.

    ``threads``: the ``rk4`` runner's map over a chunk's samples on that many
    threads (the same numbers as one).

    Raises
    ------
    ProblemError
        Bad ``dispersions``.
    IntegrationError
        ``backend="compiled"`` and no compiler, or compiling failed.
    """
    model = build_model(problem) if model is None else model
    plan = dispersion_plan(problem, model, source)
    if backend == "rk4":
        fast = fast_runner(model, problem.simulation, threads=threads)
        return SampleEvaluator(model, plan, problem, fast,
                               batch_runner(model, problem.simulation, "compiled", settings))
    return SampleEvaluator(model, plan, problem,
                           batch_runner(model, problem.simulation, backend, settings))
