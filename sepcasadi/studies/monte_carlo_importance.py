"""Rare failures: FORM design points per mode, then importance sampling around them.

The Monte Carlo study calls :func:`run_importance` when plain sampling sees
too few failures. It finds every failure mode's design point
(:func:`~sepcasadi.studies.monte_carlo_form.run_form`, started from the
plain samples nearest failure), draws from the mixture of shifted normals
around the reachable ones plus a defensive share of the nominal density
(:mod:`sepcasadi.studies.monte_carlo_mixture`), judges every sample by the
one verdict, and estimates ``p`` with its interval and effective sample
sizes (:mod:`sepcasadi.studies.monte_carlo_weighted`). No design point
(every mode unreachable or the NLP failing): the proposal is the nominal
density alone, and the estimate says what it rests on.

The importance samples run on this process (not on Dask), in chunks, with
the same evaluator as the plain run; the FORM NLPs run on compiled C unless
the plain run is on the VM.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from sepcasadi.runtime.progress import SILENT, Progress
from sepcasadi.runtime.verdict import CORE_CONTACT, PAIR_BEFORE_CLEAR
from sepcasadi.studies.monte_carlo_eval import ChunkResult, SampleEvaluator
from sepcasadi.studies.monte_carlo_form import (
    CORE_MODE,
    PAIR_MODE,
    FormStudy,
    PlainSamples,
    run_form,
)
from sepcasadi.studies.monte_carlo_mixture import Mixture, values_of_z
from sepcasadi.studies.monte_carlo_verdict import REQUIREMENT, ChunkVerdict
from sepcasadi.studies.monte_carlo_weighted import WeightedEstimate, weighted_estimate

#: ``verdict_of(evaluator, chunk) -> ChunkVerdict`` (the Monte Carlo study's one verdict)
VerdictOf = Callable[[SampleEvaluator, ChunkResult], ChunkVerdict]


@dataclass(frozen=True)
class ImportanceResult:
    """FORM per mode, the proposal, and the weighted estimate of its samples."""

    form: FormStudy
    mixture: Mixture
    estimate: WeightedEstimate
    seed: int
    failure_class_counts: dict[str, int]


def mode_labels(v: ChunkVerdict, strapons: tuple[str, ...]) -> np.ndarray:
    """Per sample its failure mode's name (``core:<s>``, ``pair_before_clear:<a>-<b>``,
    or the failure class), "" where it does not fail."""
    out = np.full(len(v.failure_class), "", dtype=object)
    for r, cls in enumerate(v.failure_class):
        if cls in (CORE_CONTACT, REQUIREMENT):
            i = next((i for i in range(len(strapons)) if v.strapon_class[r, i] == cls), 0)
            out[r] = f"{CORE_MODE}:{strapons[i]}"
        elif cls == PAIR_BEFORE_CLEAR:
            k = next(k for k in range(len(v.pairs)) if v.pair_class[r, k] == cls)
            a, b = v.pairs[k]
            out[r] = f"{PAIR_MODE}:{strapons[a]}-{strapons[b]}"
        elif cls != "none":
            out[r] = str(cls)
    return out


def plain_samples(ev: SampleEvaluator, seed: int, plain: ChunkResult) -> PlainSamples:
    """The starts' view of a complete plain run (samples ``0 .. n-1``)."""
    z = ev.plan.normals(seed, 0, len(plain.index))[:, ev.plan.random_entries]
    return PlainSamples(np.asarray(plain.index), z, ev.model.strapon_names,
                        np.asarray(plain.clearance), np.asarray(plain.t_clearance))


def run_importance(ev: SampleEvaluator, seed: int, n: int, plain: ChunkResult,
                   verdict_of: VerdictOf, progress: Progress = SILENT, chunk: int = 50
                   ) -> ImportanceResult | None:
    """FORM, then ``n`` mixture samples and their estimate (module docstring).

    Returns None when interrupted (no estimate rather than one on fewer
    samples than asked).
    """
    form = run_form(ev.problem, ev.model, ev.plan, plain_samples(ev, seed, plain),
                    compiled=ev.runner.backend != "vm")
    points = [m for m in form.modes if m.u is not None]
    mask = ev.plan.random_entries
    centres = np.array([m.u[mask] for m in points]).reshape(len(points), int(mask.sum()))
    mix = Mixture(centres, tuple(m.mode.name for m in points))
    fails, log_w, labels = [], [], []
    counts: dict[str, int] = {}
    bar = progress.task("importance samples", n)
    try:
        for a in range(0, n, chunk):
            b = min(a + chunk, n)
            z, _, lw = mix.draw(ev.plan, seed, a, b)
            res = ev.evaluate(np.arange(a, b), values_of_z(ev.plan, z), lw)
            v = verdict_of(ev, res)
            fails.append(v.fails)
            log_w.append(lw)
            labels.append(mode_labels(v, ev.model.strapon_names))
            for c in v.failure_class[v.fails]:
                counts[str(c)] = counts.get(str(c), 0) + 1
            bar.update(b - a)
    except KeyboardInterrupt:
        return None
    finally:
        bar.close()
    est = weighted_estimate(np.concatenate(fails), np.concatenate(log_w),
                            np.concatenate(labels))
    return ImportanceResult(form, mix, est, seed, counts)
