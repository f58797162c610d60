"""``sepcasadi monte-carlo``: dispersions, probability of re-contact, on one machine or Dask.

Samples are drawn per index from ``(seed, i)`` (:mod:`sepcasadi.studies.dispersion`),
evaluated in chunks by one :class:`~sepcasadi.studies.monte_carlo_eval.SampleEvaluator`
per process (the batch runner of :mod:`sepcasadi.studies.monte_carlo_batch`:
compiled when a compiler is found), assessed by the hazard metric per
strap-on, and gathered in sample order, so the per-sample results do not
depend on the chunk size or the number of workers. ``workers`` > 1 runs the
``rk4`` backend's chunks on that many threads of this process (CasADi's
thread map: no cluster to start, no problem to ship; on 2 cores Dask was
1.28x slower than one worker, paired), up to the machine's cores; beyond
them, or for the other backends, it starts a ``dask.distributed``
LocalCluster (processes, one thread each); ``scheduler`` sends the chunks
to an existing Dask cluster instead (the workers must have sepcasadi
installed). Where the runs went is ``execution``: ``serial``, ``threads``
or ``dask``.

Backend ``auto``: ``rk4`` once its kernels are in the compiled cache (any
``n``; :mod:`sepcasadi.studies.monte_carlo_kernels`), or from
:data:`~sepcasadi.studies.monte_carlo_batch.AUTO_COMPILE_N` samples on
(compiled then, with a note of what and how long); else ``vm``. Interrupted (Ctrl-C), the study
returns what finished, marked partial.

A sample fails (counts towards ``p_collision``) by the one verdict
(:mod:`sepcasadi.studies.monte_carlo_verdict`, the classification of
:mod:`sepcasadi.runtime.verdict`): a contact with the core, two strap-ons
touching before both are clear (and after, under ``analysis.pair_contact:
failure``), its hazard minimum clearance below ``dispersions.requirement_m``,
or its integration failed; ``failures_by_class`` counts each, and pair
contacts after both are clear are counted whether they fail or not. After the run the
first ``check`` samples are re-run accurately
(:mod:`sepcasadi.studies.monte_carlo_check`). With fewer than
:data:`~sepcasadi.studies.monte_carlo_estimate.PLAIN_ENOUGH` failures, the
design point of every failure mode (FORM by IPOPT) and an importance-sampling
estimate around them follow (:mod:`sepcasadi.studies.monte_carlo_importance`);
``estimate`` is the one answer (:mod:`sepcasadi.studies.monte_carlo_estimate`).
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from sepcasadi.errors import ProblemError
from sepcasadi.model.build import build_model
from sepcasadi.model.model import VerdictRules
from sepcasadi.problem.schema import Problem
from sepcasadi.runtime.progress import SILENT, Progress, timed_step
from sepcasadi.runtime.settings import IntegratorSettings
from sepcasadi.runtime.verdict import definitions
from sepcasadi.studies.monte_carlo_batch import resolve_backend
from sepcasadi.studies.monte_carlo_check import AccuracyCheck, accuracy_check
from sepcasadi.studies.monte_carlo_dask import run_on_dask
from sepcasadi.studies.monte_carlo_estimate import (
    PLAIN_ENOUGH,
    FailureEstimate,
    failure_estimate,
)
from sepcasadi.studies.monte_carlo_eval import (
    ARRAYS,
    ChunkResult,
    SampleEvaluator,
    sample_evaluator,
)
from sepcasadi.studies.monte_carlo_fast import RK4_CHUNK
from sepcasadi.studies.monte_carlo_importance import ImportanceResult, run_importance
from sepcasadi.studies.monte_carlo_kernels import kernels_cached, record_kernels
from sepcasadi.studies.monte_carlo_stats import MonteCarloStats, monte_carlo_stats
from sepcasadi.studies.monte_carlo_subset import SubsetEstimate
from sepcasadi.studies.monte_carlo_subset_run import run_subset
from sepcasadi.studies.monte_carlo_verdict import ChunkVerdict, judge, strapon_pairs


@dataclass(frozen=True)
class MonteCarloOptions:
    """Run settings; None takes the problem's ``dispersions`` values.

    ``backend``: ``auto`` (rk4 for long runs, see
    :func:`~sepcasadi.studies.monte_carlo_batch.resolve_backend`) | ``rk4``
    (:mod:`~sepcasadi.studies.monte_carlo_fast`) | ``compiled`` | ``vm``; ``check``: samples re-run
    accurately; ``importance``: importance samples (None: as many as ``n``
    when fewer than ``PLAIN_ENOUGH`` plain samples fail, else none; 0: never);
    ``method``: the rare-event estimator, ``importance`` (FORM, then the
    mixture) or ``subset`` (subset simulation, ``importance`` samples per level).
    """

    n: int | None = None
    seed: int | None = None
    workers: int = 1
    scheduler: str | None = None
    chunk: int | None = None  # None: 50, or 256 for the rk4 backend (a chunk is one call)
    backend: str = "auto"
    check: int = 20
    importance: int | None = None
    method: str = "importance"  # the rare-event estimator: importance | subset


@dataclass(frozen=True)
class MonteCarloResult:
    """Per-sample results (in sample order) and their statistics.

    Per sample and strap-on (columns in ``strapons`` order): the hazard
    metric's ``clearance_by_strapon`` (min_clearance_m, NaN where the
    integration failed), ``t_clearance_by_strapon``, ``t_contact_by_strapon``
    (first contact with any partner; NaN: none), ``collision_by_strapon`` (a
    failure-class contact), ``t_core_contact_by_strapon``, ``t_clear_by_strapon``
    and ``parts``; per pair of ``pairs`` (strap-on indices) ``t_pair_contact``.
    ``verdict`` classifies them (:func:`~sepcasadi.studies.monte_carlo_verdict.judge`).
    """

    problem_name: str
    names: tuple[str, ...]
    strapons: tuple[str, ...]
    seed: int
    n_requested: int
    index: np.ndarray
    values: np.ndarray
    clearance_by_strapon: np.ndarray
    t_clearance_by_strapon: np.ndarray
    t_contact_by_strapon: np.ndarray
    collision_by_strapon: np.ndarray
    parts: tuple[tuple[str, ...], ...]
    failed: tuple[str | None, ...]
    requirement_m: float
    stats: MonteCarloStats
    workers: int
    elapsed_s: float
    partial: bool
    backend: str
    settings: IntegratorSettings
    entry_of: tuple[int, ...]  # per name, its dispersion entry (a group shares one)
    t_core_contact_by_strapon: np.ndarray
    t_clear_by_strapon: np.ndarray
    t_pair_contact: np.ndarray
    pairs: tuple[tuple[int, int], ...]
    rules: VerdictRules
    units: tuple[str, ...]  # per name, its unit
    definitions: dict[str, Any]  # the verdict's (runtime.verdict.definitions) and the failures'
    accuracy: AccuracyCheck | None = None
    importance: ImportanceResult | None = None
    subset: SubsetEstimate | None = None
    execution: str = "serial"  # serial | threads | dask (see module)
    compile_s: float | None = None  # the one-off compile of the kernels (None: cached)

    @property
    def estimate(self) -> FailureEstimate:
        """The one ``p_failure``: plain, importance or subset sampling (see module)."""
        return failure_estimate(self.stats, self.importance, self.subset)

    @property
    def verdict(self) -> ChunkVerdict:
        """Every sample's contacts classified, its failure class (the one verdict)."""
        return judge(self.t_core_contact_by_strapon, self.t_pair_contact,
                     self.t_clear_by_strapon, self.clearance_by_strapon,
                     np.array([f is not None for f in self.failed], dtype=bool), self.pairs,
                     self.strapons, self.rules, self.requirement_m)

    @property
    def clearance(self) -> np.ndarray:
        """Minimum over strap-ons per sample [m] (NaN where failed)."""
        return self.clearance_by_strapon.min(axis=1)

    @property
    def fails(self) -> np.ndarray:
        """Per sample: a failure class (the one verdict: a failure-class contact, below
        the requirement, or failed integration)."""
        return self.verdict.fails

    @property
    def trajectories_per_s(self) -> float:
        """Samples evaluated per second of wall time."""
        return len(self.index) / self.elapsed_s if self.elapsed_s > 0 else float("nan")


def verdict_of(ev: SampleEvaluator, res: dict | ChunkResult) -> ChunkVerdict:
    """The one verdict of merged chunk results ``res`` (a dict of :func:`_merge` or a chunk)."""
    get = res.__getitem__ if isinstance(res, dict) else lambda k: getattr(res, k)
    failed = np.array([f is not None for f in get("failed")], dtype=bool)
    return judge(get("t_core_contact"), get("t_pair_contact"), get("t_clear"), get("clearance"),
                 failed, strapon_pairs(ev.model), ev.model.strapon_names, ev.model.rules,
                 ev.requirement_m)


def chunks(n: int, size: int) -> list[tuple[int, int]]:
    """``(start, stop)`` pairs covering ``0 .. n-1``."""
    return [(a, min(a + size, n)) for a in range(0, n, max(1, size))]


def _run_local(evaluator: SampleEvaluator, seed: int, pieces: list[tuple[int, int]],
               progress: Progress, shift: np.ndarray | None = None,
               label: str = "samples") -> tuple[list[ChunkResult], bool]:
    done: list[ChunkResult] = []
    bar = progress.task(label, pieces[-1][1] if pieces else 0)
    try:
        for a, b in pieces:
            done.append(evaluator.run_chunk(seed, a, b, shift))
            bar.update(b - a)
    except KeyboardInterrupt:
        return done, True
    finally:
        bar.close()
    return done, False


def execution(opts: MonteCarloOptions, backend: str, cores: int | None = None) -> str:
    """Where the chunks run: ``dask`` (a scheduler, more workers than ``cores`` (default
    this machine's), or several workers on a backend without a thread map), ``threads``
    (several workers, ``rk4``: CasADi's thread map in this process) or ``serial``."""
    cores = cores or os.cpu_count() or 1
    if opts.scheduler is not None or opts.workers > cores:
        return "dask"
    if opts.workers <= 1:
        return "serial"
    return "threads" if backend == "rk4" else "dask"


def _run(problem: Problem, evaluator: SampleEvaluator, opts: MonteCarloOptions, source: str,
         seed: int, n: int, progress: Progress, shift: np.ndarray | None = None
         ) -> tuple[list[ChunkResult], bool]:
    size = opts.chunk or (RK4_CHUNK if evaluator.runner.backend == "rk4" else 50)
    pieces = chunks(n, size)
    if execution(opts, evaluator.runner.backend) == "dask":
        return run_on_dask(problem, source, seed, pieces, opts.workers, opts.scheduler,
                           progress, evaluator.runner.backend, shift)
    return _run_local(evaluator, seed, pieces, progress, shift,
                      "samples" if shift is None else "importance samples")


def _merge(done: list[ChunkResult]) -> dict[str, np.ndarray | tuple]:
    done = sorted(done, key=lambda c: int(c.index[0]))
    out: dict[str, np.ndarray | tuple] = {
        k: np.concatenate([getattr(c, k) for c in done])
        for k in ("index", "values", "log_weight", *ARRAYS)}
    out["parts"] = tuple(p for c in done for p in c.parts)
    out["failed"] = tuple(f for c in done for f in c.failed)
    return out


def _importance(ev: SampleEvaluator, opts: MonteCarloOptions, seed: int, n_is: int,
                plain: dict, progress: Progress) -> ImportanceResult | None:
    size = opts.chunk or (RK4_CHUNK if ev.runner.backend == "rk4" else 50)
    return run_importance(ev, seed, n_is, ChunkResult(**plain), verdict_of, progress, size)


def run_monte_carlo(problem: Problem, options: MonteCarloOptions | None = None,
                    progress: Progress = SILENT, source: str | Path = "problem"
                    ) -> MonteCarloResult:
    """Draw, evaluate and summarise the dispersed samples (see module).

    Raises
    ------
    ProblemError
        Bad ``dispersions`` (checked before any sample runs), or Dask asked
        for and not installed.
    KeyboardInterrupt
        Interrupted before any chunk finished (nothing to report).
    """
    opts = options or MonteCarloOptions()
    n = problem.dispersions.n if opts.n is None else opts.n
    seed = problem.dispersions.seed if opts.seed is None else opts.seed
    if n < 1:
        raise ProblemError(f"{source}: -n: the number of samples must be at least 1, got {n}")
    model = build_model(problem)
    cached = opts.backend in ("auto", "rk4") and kernels_cached(model, problem.simulation)
    backend = resolve_backend(opts.backend, n, cached)
    threads = opts.workers if execution(opts, backend) == "threads" else 1
    compile_s = None
    if backend == "rk4" and not cached:
        done_compiling = timed_step(progress, "compiling the Monte Carlo kernels (one-off, "
                                              "cached)")
        ev = sample_evaluator(problem, str(source), backend, model=model, threads=threads)
        compile_s = done_compiling()
        record_kernels(model, problem.simulation)
    else:
        ev = sample_evaluator(problem, str(source), backend, model=model, threads=threads)
    start = time.perf_counter()
    done, partial = _run(problem, ev, opts, str(source), seed, n, progress)
    if not done:
        raise KeyboardInterrupt
    elapsed = time.perf_counter() - start
    res = _merge(done)
    req = problem.dispersions.requirement_m
    verdict = verdict_of(ev, res)
    fails = verdict.fails
    per_sample = np.min(res["clearance"], axis=1)
    check = None if partial else accuracy_check(ev, ChunkResult(**res), opts.check)
    few = np.count_nonzero(fails) < PLAIN_ENOUGH
    n_is = opts.importance if opts.importance is not None else (n if few else 0)
    rare = sub = None
    if opts.method not in ("importance", "subset"):
        raise ProblemError(f"{source}: --method: {opts.method!r} is not importance or subset")
    if n_is > 0 and not partial and opts.method == "subset":
        sub = run_subset(ev, seed, n_is, verdict_of)
    elif n_is > 0 and not partial:
        rare = _importance(ev, opts, seed, n_is, res, progress)
    return MonteCarloResult(
        problem.name, ev.plan.names, ev.model.strapon_names, seed, n,
        res["index"], res["values"], res["clearance"], res["t_clearance"], res["t_contact"],
        res["collision"], res["parts"], res["failed"], req,
        monte_carlo_stats(ev.plan.names, res["values"], per_sample, verdict,
                          ev.model.strapon_names),
        max(1, opts.workers), elapsed, partial, ev.runner.backend, ev.runner.settings,
        ev.plan.entry_of, res["t_core_contact"], res["t_clear"], res["t_pair_contact"],
        strapon_pairs(ev.model),
        ev.model.rules, tuple(ev.model.params.units[i] for i in ev.plan.indices),
        _definitions(problem, ev), check, rare, sub, execution(opts, ev.runner.backend),
        compile_s)


def _definitions(problem: Problem, ev: SampleEvaluator) -> dict[str, Any]:
    """The one verdict's definitions, with what makes a Monte Carlo sample fail."""
    base = definitions(ev.model.rules, problem.analysis.clear_distance)
    return {**base, "analysis_requirement_m": base["requirement_m"],
            "requirement_m": ev.requirement_m,
            "requirement": "dispersions.requirement_m: a sample with no failure contact fails "
                           "when its hazard min_clearance_m is below it",
            "failure_class": "per sample: failed (integration), else the class of its earliest "
                             "failure-class contact (core, pair_before_clear, or "
                             "pair_after_clear under analysis.pair_contact: failure), else "
                             "requirement, else none; the counts sum to the failures"}
