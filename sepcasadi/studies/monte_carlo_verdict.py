"""The one verdict of every Monte Carlo sample, for a whole chunk at once.

Every backend (rk4, compiled and VM batch, the accurate re-run of the
accuracy check) reports, per sample, each strap-on's first contact with the
core (``t_core``), each pair's first contact (``t_pair``, one column per pair
of :func:`strapon_pairs`) and each strap-on's ``t_clear``; :func:`judge`
classifies them with the vectorised functions of
:mod:`sepcasadi.runtime.verdict`, the ones :func:`~sepcasadi.runtime.hazard.hazard_metric`
uses, so no backend has a verdict of its own.

A sample fails (its ``failure_class``, one per sample) when its integration
failed (``failed``), else by its earliest failure-class contact (``core``,
``pair_before_clear``, or ``pair_after_clear`` under
``analysis.pair_contact: failure``), else when its hazard minimum clearance
is below the Monte Carlo requirement (``requirement``), else not (``none``).
Per strap-on the same, over its own contacts (as either member of a pair)
and its own minimum clearance.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sepcasadi import names
from sepcasadi.model.model import Model, VerdictRules
from sepcasadi.runtime.verdict import (
    CORE_CONTACT,
    PAIR_AFTER_CLEAR,
    PAIR_BEFORE_CLEAR,
    failure_mask,
    pair_class,
    verdict_words,
)

NONE = "none"
REQUIREMENT = "requirement"
FAILED = "failed"
#: Every value of ``failure_class`` but ``none``: the failure counts sum over these.
FAILURE_CLASSES = (CORE_CONTACT, PAIR_BEFORE_CLEAR, PAIR_AFTER_CLEAR, REQUIREMENT, FAILED)


def strapon_pairs(model: Model) -> tuple[tuple[int, int], ...]:
    """Pairs ``(i, j)`` of strap-ons with a clearance output, ``i`` first in the model.

    The order of :class:`~sepcasadi.runtime.hazard.HazardEvaluator`'s
    ``layout[i]["pairs"]`` (one clearance per pair, held by the first).
    """
    tab, s = model.output_table.names, model.strapon_names
    return tuple((i, j) for i, a in enumerate(s) for j, b in enumerate(s)
                 if a != b and names.clearance(a, b) in tab)


@dataclass(frozen=True)
class ChunkVerdict:
    """The classified contacts of a chunk: rows samples; ``(m, ns)`` per strap-on.

    ``pair_class`` ``(m, n_pairs)``: the class of each pair's first contact
    (``""``: none). Per strap-on: ``collision`` (a failure-class contact of
    its own), ``t_contact`` [s] and ``partner`` of its first contact (any
    class; NaN and ``""``: none), ``failure_class``. Per sample:
    ``failure_class`` (module) and ``pair_after_clear`` (a pair contact after
    both were clear, failure or not). ``verdict`` per sample and
    ``strapon_verdict`` per strap-on: the words of
    :func:`~sepcasadi.runtime.verdict.verdict_words` (``failed`` where the
    integration failed).
    """

    pair_class: np.ndarray
    collision: np.ndarray
    t_contact: np.ndarray
    partner: np.ndarray
    strapon_class: np.ndarray
    failure_class: np.ndarray
    pair_after_clear: np.ndarray
    verdict: np.ndarray
    strapon_verdict: np.ndarray
    pairs: tuple[tuple[int, int], ...] = ()

    def pair_after_clear_of(self, i: int) -> np.ndarray:
        """Per sample: strap-on ``i`` has a pair contact after both were clear."""
        cols = [k for k, ab in enumerate(self.pairs) if i in ab]
        if not cols:
            return np.zeros(len(self.failure_class), dtype=bool)
        return (self.pair_class[:, cols] == PAIR_AFTER_CLEAR).any(axis=1)

    @property
    def fails(self) -> np.ndarray:
        """Per sample: any failure (``failure_class`` not ``none``)."""
        return self.failure_class != NONE


def _earliest(times: list[np.ndarray], labels: list[np.ndarray], m: int
              ) -> tuple[np.ndarray, np.ndarray]:
    """Per row, the smallest finite time of ``times`` (NaN: none) and its label ("")."""
    if not times:
        return np.full(m, np.nan), np.full(m, "", dtype=object)
    t = np.column_stack([np.where(np.isfinite(x), x, np.inf) for x in times])
    k = np.argmin(t, axis=1)  # ties: the first candidate (the core contact comes first)
    rows = np.arange(m)
    lab = np.column_stack(labels).astype(object)[rows, k]
    best = t[rows, k]
    return np.where(np.isfinite(best), best, np.nan), np.where(np.isfinite(best), lab, "")


def _class_of(fail_t: list[np.ndarray], fail_c: list[np.ndarray], below: np.ndarray,
              failed: np.ndarray) -> np.ndarray:
    """``failed``, else the earliest failure contact's class, else ``requirement``/``none``."""
    m = len(below)
    _, first = _earliest(fail_t, fail_c, m)
    out = np.where(first != "", first, np.where(below, REQUIREMENT, NONE))
    return np.where(failed, FAILED, out).astype(object)


def judge(t_core: np.ndarray, t_pair: np.ndarray, t_clear: np.ndarray, clearance: np.ndarray,
          failed: np.ndarray, pairs: tuple[tuple[int, int], ...], strapons: tuple[str, ...],
          rules: VerdictRules, requirement_m: float) -> ChunkVerdict:
    """Classify a chunk's contacts (module docstring).

    Parameters
    ----------
    t_core, t_clear, clearance
        ``(m, ns)``: first contact with the core [s] (NaN: none), when each
        strap-on is clear [s] (NaN: never) and its hazard minimum clearance [m].
    t_pair
        ``(m, len(pairs))``: each pair's first contact [s] (NaN: none).
    failed
        ``(m,)`` bool: the integration failed (nothing else is read there).
    pairs, strapons
        :func:`strapon_pairs`, the model's strap-on names.
    rules, requirement_m
        ``model.rules`` (``pair_contact``) and ``dispersions.requirement_m`` [m].
    """
    m, ns = t_core.shape
    failed = np.asarray(failed, dtype=bool)
    core_cls = np.where(np.isfinite(t_core), CORE_CONTACT, "").astype(object)
    core_fail = failure_mask(core_cls, rules) & ~failed[:, None]
    pcls = np.full((m, len(pairs)), "", dtype=object)
    for k, (a, b) in enumerate(pairs):
        hit = np.isfinite(t_pair[:, k])
        pcls[:, k] = np.where(hit, pair_class(t_pair[:, k], t_clear[:, a], t_clear[:, b]), "")
    pair_fail = failure_mask(pcls, rules) & ~failed[:, None]
    with np.errstate(invalid="ignore"):
        below = ~(clearance >= requirement_m)  # NaN counts as below
    collision = core_fail.copy()
    t_first, partner, s_class = (np.full((m, ns), np.nan), np.full((m, ns), "", dtype=object),
                                 np.full((m, ns), NONE, dtype=object))
    for i in range(ns):
        mine = [k for k, ab in enumerate(pairs) if i in ab]
        other = [strapons[b if a == i else a] for a, b in (pairs[k] for k in mine)]
        times = [t_core[:, i]] + [t_pair[:, k] for k in mine]
        labels = [np.full(m, names.CORE, dtype=object)] + [np.full(m, o, dtype=object)
                                                           for o in other]
        t_first[:, i], partner[:, i] = _earliest(times, labels, m)
        for k in mine:
            collision[:, i] |= pair_fail[:, k]
        fail_t = [np.where(core_fail[:, i], t_core[:, i], np.nan)]
        fail_t += [np.where(pair_fail[:, k], t_pair[:, k], np.nan) for k in mine]
        fail_c = [core_cls[:, i]] + [pcls[:, k] for k in mine]
        s_class[:, i] = _class_of(fail_t, fail_c, below[:, i], failed)
    fail_t = [np.where(core_fail[:, i], t_core[:, i], np.nan) for i in range(ns)]
    fail_t += [np.where(pair_fail[:, k], t_pair[:, k], np.nan) for k in range(len(pairs))]
    fail_c = [core_cls[:, i] for i in range(ns)] + [pcls[:, k] for k in range(len(pairs))]
    sample = _class_of(fail_t, fail_c, below.any(axis=1), failed)
    after = (pcls == PAIR_AFTER_CLEAR).any(axis=1) if pairs else np.zeros(m, dtype=bool)
    words = np.where(failed, FAILED, verdict_words(collision.any(axis=1),
                                                   np.min(clearance, axis=1), requirement_m))
    body_words = np.where(failed[:, None], FAILED,
                          verdict_words(collision, clearance, requirement_m))
    return ChunkVerdict(pcls, collision, t_first, partner, s_class, sample, after,
                        words.astype(object), body_words.astype(object), pairs)
