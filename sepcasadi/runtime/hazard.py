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

import math
from dataclasses import dataclass, field, replace
from typing import Any

import casadi as ca
import numpy as np

from sepcasadi import names
from sepcasadi.model.clearance import FEATURES, N_FEATURES
from sepcasadi.model.model import Model
from sepcasadi.runtime.hazard_grid import HAZARD_OUTPUTS, hazard_function, hazard_rows
from sepcasadi.runtime.hazard_refine import contact_before, event, first_contact, minimum
from sepcasadi.runtime.hermite import BetweenSamples, OutputRows
from sepcasadi.runtime.simulate import Trajectory
from sepcasadi.runtime.verdict import (
    CLEAR,
    CORE_CONTACT,
    Contact,
    definitions,
    failure_mask,
    pair_class,
    verdict_reason,
    verdict_words,
)


@dataclass(frozen=True)
class HazardEvaluator:
    """What :func:`hazard_metric` builds once per model and grid length (reusable).

    ``grid`` is :func:`hazard_function`; ``rows`` evaluates each strap-on's
    clearance, parts, stroke left and clear margin between output times;
    ``layout[i]`` gives their positions for strap-on i (stroke, beta: None
    when absent), and ``layout[i]["pairs"][other]`` those of its clearance to
    strap-on ``other`` and of its parts (only where ``i`` comes first: the
    model has one clearance per pair).
    """

    grid: ca.Function
    rows: OutputRows
    layout: tuple[dict[str, Any], ...]

    @classmethod
    def of(cls, model: Model, n: int) -> HazardEvaluator:
        """Build for ``model`` on a grid of ``n`` output times."""
        tab, rows, layout = model.output_table, [], []

        def at(name: str) -> int | None:
            if name not in tab.names:
                return None
            rows.append(tab.index(name))
            return len(rows) - 1

        for s in model.strapon_names:
            i_c, i_s, i_m = hazard_rows(model, s)
            entry: dict[str, Any] = {}
            for key, row in (("c", i_c), ("parts", tab.index(names.clearance_parts(s))),
                             ("s", i_s), ("m", i_m)):
                entry[key] = None if row is None else len(rows)
                if row is not None:
                    rows.append(row)
            entry["beta"] = at(names.output(s, "beta"))
            entry["pairs"] = {}
            for other in model.strapon_names:
                key = names.clearance(s, other)
                if other != s and key in tab.names:
                    entry["pairs"][other] = (at(key), at(names.clearance_parts(s, other)))
            layout.append(entry)
        return cls(hazard_function(n), OutputRows(model, rows), tuple(layout))


@dataclass(frozen=True)
class StraponHazard:
    """The hazard metric and verdict of one strap-on (module docstring); [s], [m]."""

    name: str
    collision: bool
    min_clearance_m: float
    t_min_clearance_s: float
    parts: tuple[str, str]  # (feature of the strap-on, feature of the core)
    clearance_at_clear_m: float
    initial_clearance_m: float
    t_release_s: float
    t_clear_s: float | None
    t_first_contact_s: float | None  # any contact, failure or not
    min_plume_clearance_m: float | None = None  # from release to t_final; None: no plume
    grid_min_clearance_m: float | None = None  # min of the sampled interpolant (NLP form)
    contacts: tuple[Contact, ...] = ()  # this strap-on's contacts, earliest first
    verdict: str = CLEAR
    reason: str = ""

    def as_summary(self) -> dict[str, Any]:
        """The contract keys of summary.json's ``bodies.<name>`` (README, "Command line")."""
        return {"collision": self.collision, "verdict": self.verdict, "reason": self.reason,
                "min_clearance_m": self.min_clearance_m,
                "t_min_clearance_s": self.t_min_clearance_s, "parts": list(self.parts),
                "clearance_at_clear_m": self.clearance_at_clear_m,
                "initial_clearance_m": self.initial_clearance_m,
                "t_release_s": self.t_release_s, "t_clear_s": self.t_clear_s,
                "t_first_contact_s": self.t_first_contact_s,
                "contacts": [c.as_summary() for c in self.contacts]}


@dataclass(frozen=True)
class HazardMetric:
    """The hazard metric and the one verdict of a trajectory: per strap-on and overall.

    ``contacts`` holds every contact once (a pair contact under the strap-on
    that comes first); ``collision`` is true exactly when one is a failure
    (:mod:`sepcasadi.runtime.verdict`).
    """

    collision: bool
    min_clearance_m: float
    t_first_contact_s: float | None
    bodies: tuple[StraponHazard, ...]
    warnings: tuple[str, ...] = ()
    contacts: tuple[Contact, ...] = ()
    verdict: str = CLEAR
    reason: str = ""
    definitions: dict[str, Any] = field(default_factory=dict)

    def body(self, name: str) -> StraponHazard:
        """The metric of strap-on ``name``."""
        return next(b for b in self.bodies if b.name == name)

    @property
    def t_first_failure_s(self) -> float | None:
        """Time of the first failure-class contact (None: no collision)."""
        times = [c.t_s for c in self.contacts if c.failure]
        return min(times) if times else None

    def as_summary(self) -> dict[str, Any]:
        """The contract keys of summary.json (README, "Command line"), heads aside."""
        return {"collision": self.collision, "verdict": self.verdict, "reason": self.reason,
                "min_clearance_m": self.min_clearance_m,
                "t_first_contact_s": self.t_first_contact_s,
                "t_first_failure_s": self.t_first_failure_s,
                "contacts": [c.as_summary() for c in self.contacts],
                "bodies": {b.name: b.as_summary() for b in self.bodies},
                "definitions": dict(self.definitions)}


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


@dataclass(frozen=True)
class _Touch:
    """A first contact found on one clearance row, before it is classified."""

    body: str
    partner: str
    t_s: float
    code: int  # parts code, 8 * feature of body + feature of partner
    depth_m: float
    beta_rad: float  # largest |beta| of the two bodies at the contact (0: no aero)


def _abs_beta(bs_rows: np.ndarray, lay: dict[str, Any]) -> float:
    return 0.0 if lay["beta"] is None else abs(float(bs_rows[lay["beta"]]))


def _touch(t: np.ndarray, c: np.ndarray, bs: BetweenSamples, k: int, k_parts: int,
           t_hit: float, body: str, partner: str, lays: list[dict[str, Any]]) -> _Touch:
    """The contact on row ``k`` at ``t_hit``: its parts, depth and the bodies' |beta|."""
    there = bs.at(t_hit)
    depth, _ = minimum(t, c, bs, k, t_hit, float(t[-1]))
    return _Touch(body, partner, t_hit, int(round(there[k_parts])), min(depth, 0.0),
                  max(_abs_beta(there, lay) for lay in lays))


def _strapon(traj: Trajectory, i: int, ev: HazardEvaluator,
             bs: BetweenSamples) -> tuple[StraponHazard, list[str], list[_Touch]]:
    s, t, lay = traj.model.strapon_names[i], traj.t, ev.layout[i]
    c = np.asarray(traj[names.clearance(s)], dtype=float)
    stroke = _row(traj, names.output(s, "spring_stroke_left"), 0.0)
    t_rel, released = event(t, stroke, bs, lay["s"], 1.0)
    t_clr, cleared = event(t, np.asarray(traj[names.output(s, "clear_margin")]), bs, lay["m"],
                            -1.0)
    warn = []
    if not released:
        warn.append(f"{s}: its springs are still within their stroke at t_final = {t[-1]:g} s")
    if not cleared:
        warn.append(f"{s}: not clear of the core by t_final = {t[-1]:g} s; its hazard interval "
                    "ends there")
    t_end = max(t_rel, t_clr)
    c_min, t_min = minimum(t, c, bs, lay["c"], t_rel, t_end)
    fa, fb = divmod(int(round(bs.at(t_min)[lay["parts"]])), N_FEATURES)
    t_core = first_contact(t, c, bs, lay["c"])
    if c_min <= 0 and (t_core is None or t_core > t_min):
        t_core = contact_before(t, bs, lay["c"], t_min)
    touches = [] if t_core is None else [
        _touch(t, c, bs, lay["c"], lay["parts"], t_core, s, names.CORE, [lay])]
    for other, (k, k_parts) in lay["pairs"].items():
        cp = np.asarray(traj[names.clearance(s, other)], dtype=float)
        t_pair = first_contact(t, cp, bs, k)
        if t_pair is not None:
            j = traj.model.strapon_names.index(other)
            touches.append(_touch(t, cp, bs, k, k_parts, t_pair, s, other,
                                  [lay, ev.layout[j]]))
    plume_key = names.output(s, "clearance_plume")
    plume = None
    if plume_key in traj.model.output_table.names:
        plume = float(np.min(np.asarray(traj[plume_key])[t >= t_rel - 1e-12]))
    body = StraponHazard(
        name=s, collision=False, min_clearance_m=c_min, t_min_clearance_s=t_min,
        parts=(_label(traj.model, traj.p, fa, f"strapons.{s}"),
               _label(traj.model, traj.p, fb, "core")),
        clearance_at_clear_m=float(bs.at(t_end)[lay["c"]]), initial_clearance_m=float(c[0]),
        t_release_s=t_rel, t_clear_s=t_clr if cleared else None,
        t_first_contact_s=None, min_plume_clearance_m=plume,
        grid_min_clearance_m=_grid_values(traj, s, ev.grid)["min_clearance"])
    return body, warn, touches


def _prefix(model: Model, body: str) -> str:
    return "core" if body == names.CORE else f"strapons.{body}"


def _classify(traj: Trajectory, bodies: list[StraponHazard],
              touches: list[_Touch]) -> list[Contact]:
    """Contacts with their class and failure flag (:mod:`sepcasadi.runtime.verdict`)."""
    rules, clear = traj.model.rules, {b.name: b.t_clear_s for b in bodies}
    pair = [x for x in touches if x.partner != names.CORE]
    pair_cls = pair_class([x.t_s for x in pair], [clear[x.body] for x in pair],
                          [clear[x.partner] for x in pair]) if pair else []
    cls = iter(pair_cls)
    out = []
    for x in touches:
        k = CORE_CONTACT if x.partner == names.CORE else str(next(cls))
        fa, fb = divmod(x.code, N_FEATURES)
        limits = [rules.beta_limit(b) for b in (x.body, x.partner)]
        limit = min((v for v in limits if v is not None), default=None)
        out.append(Contact(
            body=x.body, partner=x.partner, t_s=x.t_s,
            feature=_label(traj.model, traj.p, fa, _prefix(traj.model, x.body)),
            partner_feature=_label(traj.model, traj.p, fb, _prefix(traj.model, x.partner)),
            depth_m=x.depth_m, contact_class=k,
            failure=bool(failure_mask([k], rules)[0]),
            outside_aero_validity=limit is not None and x.beta_rad > limit,
            max_abs_beta_deg=math.degrees(x.beta_rad) if limit is not None else None))
    return sorted(out, key=lambda c: c.t_s)


def _judged(body: StraponHazard, contacts: list[Contact], requirement: float) -> StraponHazard:
    """``body`` with its contacts (as body or partner), collision and verdict."""
    mine = tuple(c for c in contacts if body.name in (c.body, c.partner))
    mine = tuple(c if c.body == body.name else _as_seen_by(c, body.name) for c in mine)
    collision = any(c.failure for c in mine)
    word = str(verdict_words([collision], [body.min_clearance_m], requirement)[0])
    return replace(body, collision=collision, contacts=mine,
                   t_first_contact_s=min((c.t_s for c in mine), default=None), verdict=word,
                   reason=verdict_reason(body.name, collision, mine, body.min_clearance_m,
                                         body.t_min_clearance_s, requirement))


def _as_seen_by(c: Contact, name: str) -> Contact:
    """A pair contact from the other strap-on's side (body and partner swapped)."""
    return replace(c, body=name, partner=c.body, feature=c.partner_feature,
                   partner_feature=c.feature)


def hazard_metric(traj: Trajectory, evaluator: HazardEvaluator | None = None) -> HazardMetric:
    """The hazard metric and the one verdict of a trajectory (module docstring).

    ``evaluator`` (from :meth:`HazardEvaluator.of`) saves its build (~50 ms)
    when many trajectories of one model are assessed.
    """
    ev = evaluator or HazardEvaluator.of(traj.model, len(traj.t))
    bs = ev.rows.on(traj)
    bodies, warnings, touches = [], [], []
    for i in range(len(traj.model.strapon_names)):
        b, w, x = _strapon(traj, i, ev, bs)
        bodies.append(b)
        warnings.extend(w)
        touches.extend(x)
    contacts = _classify(traj, bodies, touches)
    rules = traj.model.rules
    bodies = [_judged(b, contacts, rules.requirement_m) for b in bodies]
    collision = any(c.failure for c in contacts)
    worst = min(bodies, key=lambda b: b.min_clearance_m)
    word = str(verdict_words([collision], [worst.min_clearance_m], rules.requirement_m)[0])
    failing = [b for b in bodies if b.collision]
    lead = min(failing, key=lambda b: min(c.t_s for c in b.contacts if c.failure)) \
        if failing else worst
    clear_distance = float(traj.p[traj.model.params.index("analysis.clear_distance")]) \
        if "analysis.clear_distance" in traj.model.params.names else 0.0
    return HazardMetric(
        collision=collision,
        min_clearance_m=worst.min_clearance_m,
        t_first_contact_s=min((c.t_s for c in contacts), default=None),
        bodies=tuple(bodies), warnings=tuple(warnings), contacts=tuple(contacts),
        verdict=word, reason=lead.reason, definitions=definitions(rules, clear_distance))
