"""The hazard metric of a separation: each strap-on's clearance while it passes the core.

Definition
----------
For strap-on s with clearance to the core c(t) (``names.clearance(s)``,
:mod:`sepcasadi.model.clearance`):

- ``t_release``: the end of its spring stroke, the first time the largest
  ``compression - extension`` of its springs (``spring_stroke_left``)
  falls to zero (0 without springs);
- ``t_clear``: the first time its nose tip is ``analysis.clear_distance``
  aft of the core's aft face (``clear_margin`` rises through zero); if that
  never happens by ``t_final`` the interval ends at ``t_final``,
  ``t_clear`` is None and a warning says so;
- ``min_clearance_m = min of c(t) over [t_release, t_clear]``, with its
  time ``t_min_clearance_s`` and the parts (feature of s, feature of the
  core) achieving it; ``clearance_at_clear_m = c(t_clear)`` (a late
  re-approach shows here); ``initial_clearance_m = c(0)``;
- ``t_first_contact_s``: the first time c, or its clearance to another
  strap-on, reaches zero over the whole run (None if never); the strap-on
  collides if there is one.

Top level: ``collision`` (any strap-on), ``min_clearance_m`` (over the
strap-ons) and ``t_first_contact_s`` (the earliest).

How it is computed (reported values)
-----------------------------------
Between output times the state is the cubic Hermite interpolant of the
samples and their rates (:mod:`sepcasadi.runtime.hermite`, error
``dt^4 max|x''''| / 384``), and the outputs are evaluated on it exactly.
Event times are found on it by regula falsi in the bracket of the first
sign change on the grid; the minimum is the smallest of the two end
values, the samples strictly inside, and golden-section minima over the
two output intervals around each local minimum of the samples within
``REFINE_WITHIN`` of the lowest. A contact is also looked for between
samples: each local minimum of the samples below ``DIP_WITHIN`` is refined,
and if it reaches zero the contact is the zero before it (for the
clearance to the core and to each other strap-on). Measured on the
re-approach case: the same numbers to 1e-9 m and 1e-8 s on 10 ms and
0.25 ms output grids. (A sampled minimum alone errs by up to
``max|c''| dt^2 / 8``, and ``c''`` is large where a strap-on point slides
at speed v past a corner of the core at distance a: ``c'' ~ v^2 / a``,
~400 m/s^2 there, 1.7 mm on a 5 or 10 ms grid.)

Differentiable form (for the NLPs): :mod:`sepcasadi.runtime.hazard_grid`,
reported here as ``grid_min_clearance_m``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np

from sepcasadi import names
from sepcasadi.model.clearance import FEATURES, N_FEATURES
from sepcasadi.model.model import Model
from sepcasadi.runtime.hazard_grid import HAZARD_OUTPUTS, hazard_function, hazard_rows
from sepcasadi.runtime.hermite import BetweenSamples, OutputRows
from sepcasadi.runtime.simulate import Trajectory

#: Local minima of the samples refined for the minimum: those within this of
#: the lowest [m] (far above the largest sampling shortfall, max|c''| dt^2 / 8,
#: 1.7 mm on a 5 ms grid; see "How it is computed").
REFINE_WITHIN = 0.02
#: A local minimum of the samples below this [m] is refined to look for a
#: contact between samples (same reasoning).
DIP_WITHIN = 0.02


@dataclass(frozen=True)
class HazardEvaluator:
    """What :func:`hazard_metric` builds once per model and grid length (reusable).

    ``grid`` is :func:`hazard_function`; ``rows`` evaluates each strap-on's
    clearance, parts, stroke left and clear margin between output times;
    ``layout[i]`` gives their positions for strap-on i (stroke: None), and
    ``layout[i]["pairs"]`` those of its clearances to the other strap-ons.
    """

    grid: ca.Function
    rows: OutputRows
    layout: tuple[dict[str, Any], ...]

    @classmethod
    def of(cls, model: Model, n: int) -> HazardEvaluator:
        """Build for ``model`` on a grid of ``n`` output times."""
        tab, rows, layout = model.output_table, [], []
        for s in model.strapon_names:
            i_c, i_s, i_m = hazard_rows(model, s)
            entry: dict[str, Any] = {}
            for key, row in (("c", i_c), ("parts", tab.index(names.output(s, "clearance_parts"))),
                             ("s", i_s), ("m", i_m)):
                entry[key] = None if row is None else len(rows)
                if row is not None:
                    rows.append(row)
            entry["pairs"] = {}
            for key in tab.names:
                if _is_pair(key, s):
                    entry["pairs"][key] = len(rows)
                    rows.append(tab.index(key))
            layout.append(entry)
        return cls(hazard_function(n), OutputRows(model, rows), tuple(layout))


@dataclass(frozen=True)
class StraponHazard:
    """The hazard metric of one strap-on (module docstring); times [s], lengths [m]."""

    name: str
    collision: bool
    min_clearance_m: float
    t_min_clearance_s: float
    parts: tuple[str, str]  # (feature of the strap-on, feature of the core)
    clearance_at_clear_m: float
    initial_clearance_m: float
    t_release_s: float
    t_clear_s: float | None
    t_first_contact_s: float | None
    min_plume_clearance_m: float | None = None  # from release to t_final; None: no plume
    grid_min_clearance_m: float | None = None  # min of the sampled interpolant (NLP form)

    def as_summary(self) -> dict[str, Any]:
        """The contract keys of summary.json's ``bodies.<name>`` (README, "Command line")."""
        return {"collision": self.collision, "min_clearance_m": self.min_clearance_m,
                "t_min_clearance_s": self.t_min_clearance_s, "parts": list(self.parts),
                "clearance_at_clear_m": self.clearance_at_clear_m,
                "initial_clearance_m": self.initial_clearance_m,
                "t_release_s": self.t_release_s, "t_clear_s": self.t_clear_s,
                "t_first_contact_s": self.t_first_contact_s}


@dataclass(frozen=True)
class HazardMetric:
    """The hazard metric of a trajectory: per strap-on and over all of them."""

    collision: bool
    min_clearance_m: float
    t_first_contact_s: float | None
    bodies: tuple[StraponHazard, ...]
    warnings: tuple[str, ...] = ()

    def body(self, name: str) -> StraponHazard:
        """The metric of strap-on ``name``."""
        return next(b for b in self.bodies if b.name == name)

    def as_summary(self) -> dict[str, Any]:
        """The contract keys of summary.json (README, "Command line"), heads aside."""
        return {"collision": self.collision, "min_clearance_m": self.min_clearance_m,
                "t_first_contact_s": self.t_first_contact_s,
                "bodies": {b.name: b.as_summary() for b in self.bodies}}


def _row(traj: Trajectory, name: str, default: float) -> np.ndarray:
    if name in traj.model.output_table.names:
        return np.asarray(traj[name], dtype=float)
    return np.full(traj.t.shape, default)


def _label(model: Model, p: np.ndarray, feature: int, body_prefix: str) -> str:
    """Feature name; a body without aft frustum (``aft_length`` 0 or absent, in the
    parameters ``p``) calls its aft rim the base corner."""
    key, tab = f"{body_prefix}.surface.aft_length", model.params
    if feature == 1 and (float(p[tab.index(key)]) if key in tab.names else 0.0) == 0.0:
        return FEATURES[3]
    return FEATURES[feature]


def _grid_values(traj: Trajectory, s: str, fun: ca.Function) -> dict:
    out = dict(zip(HAZARD_OUTPUTS, fun(
        traj.t, traj[names.clearance(s)], _row(traj, names.output(s, "spring_stroke_left"), 0.0),
        traj[names.output(s, "clear_margin")]), strict=True))
    return {k: float(v) for k, v in out.items() if k not in ("entries", "times")}


def _event(t: np.ndarray, v: np.ndarray, bs: BetweenSamples, k: int | None,
           sign: float) -> tuple[float, bool]:
    """First time ``sign * v`` falls to zero or below (refined between samples), found.

    ``k`` is v's position in ``bs`` (None: v is not available; the event is at t0).
    """
    if k is None:
        return float(t[0]), True
    hit = np.flatnonzero(sign * v <= 0)
    if not hit.size:
        return float(t[-1]), False
    j = int(hit[0])
    return (float(t[0]) if j == 0 else bs.root(t[j - 1], t[j], k, sign)), True


def local_minimum_mask(c: np.ndarray) -> np.ndarray:
    """Mask of the samples not above either neighbour, along the last axis (ends against +inf).

    Shared with the Monte Carlo refinement, which applies it to a chunk (m, n).
    """
    c = np.asarray(c, dtype=float)
    pad = np.full(c.shape[:-1] + (1,), np.inf)
    return ((c <= np.concatenate([pad, c[..., :-1]], axis=-1))
            & (c <= np.concatenate([c[..., 1:], pad], axis=-1)))


def _local_minima(c: np.ndarray, inside: np.ndarray) -> np.ndarray:
    """Positions in ``inside`` (sample indices) of c's local minima on the grid, lowest first."""
    mins = inside[local_minimum_mask(c)[inside]]
    return mins[np.argsort(c[mins], kind="stable")]


def _bracket_minimum(t: np.ndarray, bs: BetweenSamples, k: int, j: int, t_lo: float,
                     t_hi: float) -> tuple[float, float]:
    """(clearance, time) of the golden-section minimum over the two intervals around sample j."""
    lo, hi = max(t[max(j - 1, 0)], t_lo), min(t[min(j + 1, len(t) - 1)], t_hi)
    t_star, c_star = bs.minimum(lo, hi, k)
    return float(c_star), float(t_star)


def _minimum(t: np.ndarray, c: np.ndarray, bs: BetweenSamples, k: int, t_rel: float,
             t_end: float) -> tuple[float, float]:
    """(clearance, time) of the minimum over [t_rel, t_end], between samples too.

    Every local minimum of the samples within ``REFINE_WITHIN`` of the lowest
    one is refined (the lowest sample need not bracket the lowest minimum: two
    dips a few millimetres apart on the grid can swap order in between).
    """
    best = min((float(bs.at(t_rel)[k]), t_rel), (float(bs.at(t_end)[k]), t_end))
    inside = np.flatnonzero((t > t_rel) & (t < t_end))
    if inside.size:
        mins = np.append(_local_minima(c, inside), inside[np.argmin(c[inside])])
        for j in np.unique(mins[c[mins] <= c[inside].min() + REFINE_WITHIN]):
            best = min(best, (float(c[j]), float(t[j])),
                       _bracket_minimum(t, bs, k, int(j), t_rel, t_end))
    return best


def _first_contact(t: np.ndarray, c: np.ndarray, bs: BetweenSamples, k: int) -> float | None:
    """First time clearance row ``k`` reaches zero, also in a dip between samples.

    A dip: a local minimum of the samples above zero but below ``DIP_WITHIN``
    whose refined minimum is not; the contact is the zero before it.
    """
    hits = []
    down = np.flatnonzero(c <= 0)
    if down.size:
        j = int(down[0])
        hits.append(float(t[0]) if j == 0 else bs.root(t[j - 1], t[j], k, 1.0))
    last = int(down[0]) if down.size else len(t)
    for j in _local_minima(c, np.arange(1, last)):
        if c[j] >= DIP_WITHIN:
            break
        c_star, t_star = _bracket_minimum(t, bs, k, int(j), t[0], t[-1])
        if c_star <= 0:
            hits.append(bs.root(t[j - 1], t_star, k, 1.0))  # c(t[j-1]) > c(t[j]) > 0
    return min(hits) if hits else None


def _contact_before(t: np.ndarray, bs: BetweenSamples, k: int, t_min: float) -> float:
    """The zero of row ``k`` before ``t_min``, where it is <= 0 but no contact was found.

    That happens when the minimum, refined next to an end of the hazard
    interval, is not a local minimum of the whole grid's samples; the sample
    before ``t_min`` is then > 0 (else a sampled zero would be the contact).
    """
    j = max(int(np.searchsorted(t, t_min)) - 1, 0)
    return bs.root(float(t[j]), t_min, k, 1.0) if t_min > t[j] else t_min


def _strapon(traj: Trajectory, i: int, ev: HazardEvaluator,
             bs: BetweenSamples) -> tuple[StraponHazard, list[str]]:
    s, t, lay = traj.model.strapon_names[i], traj.t, ev.layout[i]
    c = np.asarray(traj[names.clearance(s)], dtype=float)
    stroke = _row(traj, names.output(s, "spring_stroke_left"), 0.0)
    t_rel, released = _event(t, stroke, bs, lay["s"], 1.0)
    t_clr, cleared = _event(t, np.asarray(traj[names.output(s, "clear_margin")]), bs, lay["m"],
                            -1.0)
    warn = []
    if not released:
        warn.append(f"{s}: its springs are still within their stroke at t_final = {t[-1]:g} s")
    if not cleared:
        warn.append(f"{s}: not clear of the core by t_final = {t[-1]:g} s; its hazard interval "
                    "ends there")
    t_end = max(t_rel, t_clr)
    c_min, t_min = _minimum(t, c, bs, lay["c"], t_rel, t_end)
    fa, fb = divmod(int(round(bs.at(t_min)[lay["parts"]])), N_FEATURES)
    hits = [x for x in [_first_contact(t, c, bs, lay["c"])] + [
        _first_contact(t, np.asarray(traj[key], dtype=float), bs, k)
        for key, k in lay["pairs"].items()] if x is not None]
    if c_min <= 0 and not any(h <= t_min for h in hits):
        hits.append(_contact_before(t, bs, lay["c"], t_min))
    plume_key = names.output(s, "clearance_plume")
    plume = None
    if plume_key in traj.model.output_table.names:
        plume = float(np.min(np.asarray(traj[plume_key])[t >= t_rel - 1e-12]))
    return StraponHazard(
        name=s, collision=bool(hits), min_clearance_m=c_min, t_min_clearance_s=t_min,
        parts=(_label(traj.model, traj.p, fa, f"strapons.{s}"),
               _label(traj.model, traj.p, fb, "core")),
        clearance_at_clear_m=float(bs.at(t_end)[lay["c"]]), initial_clearance_m=float(c[0]),
        t_release_s=t_rel, t_clear_s=t_clr if cleared else None,
        t_first_contact_s=min(hits) if hits else None, min_plume_clearance_m=plume,
        grid_min_clearance_m=_grid_values(traj, s, ev.grid)["min_clearance"]), warn


def _is_pair(key: str, strapon: str) -> bool:
    try:
        parsed = names.parse(key)
    except ValueError:
        return False
    if parsed.quantity != names.CLEARANCE or parsed.other in (None, names.CORE):
        return False
    return strapon in (parsed.body, parsed.other)


def hazard_metric(traj: Trajectory, evaluator: HazardEvaluator | None = None) -> HazardMetric:
    """The hazard metric of a trajectory (module docstring).

    ``evaluator`` (from :meth:`HazardEvaluator.of`) saves its build (~50 ms)
    when many trajectories of one model are assessed.
    """
    ev = evaluator or HazardEvaluator.of(traj.model, len(traj.t))
    bs = ev.rows.on(traj)
    bodies, warnings = [], []
    for i in range(len(traj.model.strapon_names)):
        b, w = _strapon(traj, i, ev, bs)
        bodies.append(b)
        warnings.extend(w)
    contacts = [b.t_first_contact_s for b in bodies if b.t_first_contact_s is not None]
    return HazardMetric(
        collision=bool(contacts),
        min_clearance_m=min(b.min_clearance_m for b in bodies),
        t_first_contact_s=min(contacts) if contacts else None,
        bodies=tuple(bodies), warnings=tuple(warnings))
