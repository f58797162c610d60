"""Evaluate chunks of dispersed samples: one runner per process, the hazard metric per sample.

A :class:`SampleEvaluator` is built once per process (in the command's own
process, or once per Dask worker by the plugin of
:mod:`sepcasadi.studies.monte_carlo_dask`) and then runs chunks
``start .. stop-1`` of samples: it draws them
(:mod:`sepcasadi.studies.dispersion`), integrates each through its
:class:`~sepcasadi.studies.monte_carlo_batch.BatchRunner` and keeps the
hazard metric (:mod:`sepcasadi.runtime.hazard`) per strap-on: minimum
clearance, its time and parts, its first contact with the core, each pair's
first contact and ``t_clear``, classified by the one verdict
(:func:`~sepcasadi.studies.monte_carlo_verdict.judge`). A sample
whose integration fails is kept, flagged ``failed`` with its message, and
counted as a collision by the statistics (unknown clearance is not assumed
safe).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sepcasadi import names
from sepcasadi.errors import IntegrationError
from sepcasadi.model.build import build_model
from sepcasadi.model.model import Model
from sepcasadi.problem.schema import Problem
from sepcasadi.runtime.hazard import HazardMetric
from sepcasadi.studies.dispersion import DispersionPlan, dispersion_plan
from sepcasadi.studies.monte_carlo_batch import BATCH_SETTINGS, BatchRunner, batch_runner
from sepcasadi.studies.monte_carlo_fast import FastRunner, fast_runner
from sepcasadi.studies.monte_carlo_verdict import judge, strapon_pairs


@dataclass(frozen=True)
class ChunkResult:
    """Per-sample results of one chunk (rows in sample order); NaN where failed.

    ``log_weight`` is each sample's log likelihood ratio (0 for plain
    sampling; importance sampling, :mod:`sepcasadi.studies.monte_carlo_importance`).
    """

    index: np.ndarray  # (m,) sample numbers
    values: np.ndarray  # (m, n_names) dispersed parameter values
    clearance: np.ndarray  # (m, n_strapons) min_clearance_m
    t_clearance: np.ndarray  # (m, n_strapons) t_min_clearance_s
    t_contact: np.ndarray  # (m, n_strapons) t_first_contact_s, any partner (NaN: none)
    collision: np.ndarray  # (m, n_strapons) bool: a failure-class contact (the one verdict)
    parts: tuple[tuple[str, ...], ...]  # per sample, per strap-on "strapon part/core part"
    failed: tuple[str | None, ...]  # per sample: None, or the integrator's message
    log_weight: np.ndarray  # (m,)
    t_core_contact: np.ndarray  # (m, n_strapons) first contact with the core (NaN: none)
    t_pair_contact: np.ndarray  # (m, n_pairs) each pair's first contact (strapon_pairs)
    t_clear: np.ndarray  # (m, n_strapons) t_clear_s (NaN: never clear, or failed)


#: The per-strap-on and per-pair arrays of a chunk (merged and copied by row).
ARRAYS = ("clearance", "t_clearance", "t_contact", "collision", "t_core_contact",
          "t_pair_contact", "t_clear")


def metric_arrays(metrics: list[HazardMetric | None], model: Model,
                  requirement_m: float) -> dict[str, np.ndarray]:
    """The :data:`ARRAYS` of hazard metrics (None: failed), collision by the one verdict.

    The contact times come from each metric's ``contacts``; ``collision`` and
    ``t_contact`` from :func:`~sepcasadi.studies.monte_carlo_verdict.judge`
    (the same classification the metric made; every backend goes through it).
    """
    m, ns, pairs = len(metrics), len(model.strapon_names), strapon_pairs(model)
    out = {k: np.full((m, ns), np.nan) for k in ("clearance", "t_clearance", "t_core_contact",
                                                 "t_clear")}
    out["t_pair_contact"] = np.full((m, len(pairs)), np.nan)
    col = {(model.strapon_names[a], model.strapon_names[b]): k
           for k, (a, b) in enumerate(pairs)}
    for r, h in enumerate(metrics):
        if h is None:
            continue
        for j, b in enumerate(h.bodies):
            out["clearance"][r, j] = b.min_clearance_m
            out["t_clearance"][r, j] = b.t_min_clearance_s
            out["t_clear"][r, j] = np.nan if b.t_clear_s is None else b.t_clear_s
        for c in h.contacts:
            if c.partner == names.CORE:
                out["t_core_contact"][r, model.strapon_names.index(c.body)] = c.t_s
            else:
                out["t_pair_contact"][r, col[(c.body, c.partner)]] = c.t_s
    failed = np.array([h is None for h in metrics], dtype=bool)
    v = judge(out["t_core_contact"], out["t_pair_contact"], out["t_clear"], out["clearance"],
              failed, pairs, model.strapon_names, model.rules, requirement_m)
    return {**out, "collision": v.collision, "t_contact": v.t_contact}



@dataclass(frozen=True)
class SampleEvaluator:
    """Model, runner and dispersion plan of one process."""

    model: Model
    plan: DispersionPlan
    problem: Problem
    runner: BatchRunner | FastRunner
    fallback: BatchRunner | None = None  # rk4: for the samples it cannot take (FastRunner.redo)

    @property
    def requirement_m(self) -> float:
        """The Monte Carlo requirement, ``dispersions.requirement_m`` [m]."""
        return self.problem.dispersions.requirement_m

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
        out = ChunkResult(index=np.asarray(index), values=values, parts=r.parts,
                          failed=r.failed, log_weight=lw, **{k: getattr(r, k) for k in ARRAYS})
        redo = np.flatnonzero(self.runner.redo(r))
        if not redo.size or self.fallback is None:
            return out
        slow = self._one_by_one(self.fallback, out.index[redo], values[redo], lw[redo])
        arrays = {k: getattr(out, k).copy() for k in ARRAYS}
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
                           failed=tuple(failed), log_weight=lw,
                           **metric_arrays(metrics, self.model, self.requirement_m))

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
