"""The assumption ledger: how the hazard metric moves with what the paper does not fix.

Each entry names a modelling assumption of the problem, the file's choice
and one alternative, and gives the hazard metric
(:func:`sepcasadi.runtime.hazard.hazard_metric`: collision and minimum
clearance per strap-on) of the nominal run and of the paper's adverse case
under each. The adverse case is the study's own heuristic corner (the
multiplier values of :class:`~sepcasadi.studies.heuristic.HeuristicCase`),
not re-derived for each variant: the paper's rule takes the direction from
each coefficient's sign at the start of the run, which none of these
assumptions changes (at t = 0 the strap-on flies at the free stream's speed,
does not rotate, and sits alongside the core); the AD sign decides only C_A.

The entries (an entry a problem cannot have is reported as not applicable):

- ``nozzle geometry``: aft frusta from base corner to nozzle rim, against
  plain cylinders down to the nozzle exit plane (``aft_length`` 0);
- ``dynamic pressure``: ``environment.dynamic_pressure_model`` own against
  constant (or the reverse);
- ``rate damping``: aero rate damping on (the file's ``C_mq``) against off
  (``C_mq`` 0), or on (the slender-body estimate) when the file has it off;
- ``large-angle join``: where the linear free body of the inferred reading
  hands over to the large-angle form (``two_column_fit.fitted_range_deg``):
  the file's range against the span of the two test sideslips (or the
  paper's 12 deg when the file uses that span).

Cost: one model build (~1 s) and two runs on CasADi's VM (~0.1-0.5 s each)
per entry that changes the model's structure; the damping entry reuses the
study's model. Variants run on the VM (``simulation.compiled`` false): a
compiled backend would compile a library per variant (~20 s each) for the
same equations.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from sepcasadi.model.build import build_model
from sepcasadi.model.model import Model
from sepcasadi.problem.schema import Problem
from sepcasadi.problem.variants import with_entries
from sepcasadi.runtime.hazard import HazardEvaluator, HazardMetric, hazard_metric
from sepcasadi.runtime.simulate import simulate

CASES = ("nominal", "adverse")
PAPER_RANGE_DEG = (-12.0, 12.0)  # the paper: linear fits "up to a sideslip angle of 12 deg"


@dataclass(frozen=True)
class BodyHazard:
    """One strap-on's hazard metric in one run."""

    collision: bool
    min_clearance_m: float
    t_min_clearance_s: float
    clearance_at_clear_m: float  # where the interval ends: how far off the core it left


@dataclass(frozen=True)
class Reading:
    """The hazard metric of one choice: case -> strap-on -> its metric."""

    choice: str
    cases: Mapping[str, Mapping[str, BodyHazard]]


@dataclass(frozen=True)
class LedgerEntry:
    """One assumption: the file's choice and the alternative, each with its metric."""

    name: str
    file: Reading
    alternative: Reading | None  # None: not applicable to this problem
    reason: str = ""  # why not applicable, or what the alternative edits


@dataclass(frozen=True)
class Ledger:
    """Every entry, and the multipliers of the adverse case used throughout."""

    entries: tuple[LedgerEntry, ...]
    adverse_multipliers: Mapping[str, float]


@dataclass(frozen=True)
class Variant:
    """An alternative: its label, the entries it edits, or the parameters it changes."""

    choice: str
    entries: Mapping[str, Any]
    params: Mapping[str, float]
    reason: str


def _bodies(h: HazardMetric) -> dict[str, BodyHazard]:
    return {b.name: BodyHazard(b.collision, b.min_clearance_m, b.t_min_clearance_s,
                               b.clearance_at_clear_m) for b in h.bodies}


def _runs(problem: Problem, model: Model, multipliers: Mapping[str, float],
          params: Mapping[str, float]) -> dict[str, dict[str, BodyHazard]]:
    """Hazard metric of the nominal and the adverse run of ``model``."""
    sim = problem.simulation.model_copy(update={"compiled": False})
    base = model.params.with_values(model.params.nominal(), dict(params))
    hev = None
    out = {}
    for case in CASES:
        p = base if case == "nominal" else model.params.with_values(base, dict(multipliers))
        traj = simulate(model, p, sim)
        hev = hev or HazardEvaluator.of(model, len(traj.t))
        out[case] = _bodies(hazard_metric(traj, hev))
    return out


def _bodies_of(problem: Problem) -> list[tuple[str, Any]]:
    return [("core", problem.core), *((f"strapons.{n}", s) for n, s in problem.strapons.items())]


def nozzle_variant(problem: Problem) -> tuple[str, Variant | None]:
    """Aft frusta (file) against plain cylinders to the nozzle exit plane."""
    framed = [(k, b) for k, b in _bodies_of(problem) if b.surface.aft_length > 0]
    if not framed:
        return "plain cylinders", None
    edits: dict[str, Any] = {}
    for key, _ in framed:
        edits[f"{key}.surface.aft_length"] = 0.0
        edits[f"{key}.surface.aft_radius"] = None
    return ("aft frusta (base corner to nozzle rim)",
            Variant("plain cylinders (aft_length 0)", edits, {},
                    "aft_length 0 on " + ", ".join(k for k, _ in framed)))


def pressure_variant(problem: Problem) -> tuple[str, Variant | None]:
    """The strap-on's own q against constant q (or the reverse)."""
    mine = problem.environment.dynamic_pressure_model
    other = "constant" if mine == "own" else "own"
    label = {"own": "own q (q_inf |u_S|^2 / V_inf^2)", "constant": "constant q (q_inf)"}
    return label[mine], Variant(label[other], {"environment.dynamic_pressure_model": other},
                                {}, f"environment.dynamic_pressure_model {other}")


def damping_variant(problem: Problem, model: Model) -> tuple[str, Variant | None]:
    """Rate damping on against off, on the study's own model (C_mq is a parameter)."""
    keys = [f"strapons.{n}.aero.damping.C_mq" for n, s in problem.strapons.items()
            if s.aero is not None]
    values = {k: float(model.params.values[model.params.index(k)]) for k in keys}
    if not keys:
        return "no aerodynamics", None
    if all(v == 0.0 for v in values.values()):
        return "off (C_mq 0)", Variant("on (slender-body C_mq)", {
            k: None for k in keys}, {}, "C_mq from the slender-body estimate")
    return "on (C_mq " + ", ".join(f"{v:.1f}" for v in values.values()) + "/rad)", \
        Variant("off (C_mq 0)", {}, dict.fromkeys(keys, 0.0), "C_mq 0 on every strap-on")


def join_variant(problem: Problem) -> tuple[str, Variant | None]:
    """Where the inferred reading's linear fit hands over to the large-angle form."""
    fits = {n: s.aero.free_body.two_column_fit for n, s in problem.strapons.items()
            if s.aero is not None and s.aero.free_body.form == "two_column_fit"}
    if not fits:
        forms = sorted({s.aero.free_body.form for s in problem.strapons.values()
                        if s.aero is not None})
        return "no join (form " + "/".join(forms) + ")", None
    ranges = {f.fitted_range_deg for f in fits.values()}
    mine = ranges.pop() if len(ranges) == 1 else None
    if mine is None:
        label, other = "join at the test data's edge", PAPER_RANGE_DEG
    else:
        label, other = f"linear to {mine[0]:g}..{mine[1]:g} deg, then the join", None
    edits = {f"strapons.{n}.aero.free_body.two_column_fit.fitted_range_deg":
             None if other is None else list(other) for n in fits}
    alt = ("join at the test data's edge (1.2-4 deg span)" if other is None
           else f"linear to {other[0]:g}..{other[1]:g} deg (the paper), then the join")
    return label, Variant(alt, edits, {}, "two_column_fit.fitted_range_deg "
                          + ("null" if other is None else str(list(other))))


VariantOf = Callable[[Problem, Model], tuple[str, Variant | None]]
LEDGER: tuple[tuple[str, VariantOf], ...] = (
    ("nozzle geometry", lambda p, m: nozzle_variant(p)),
    ("dynamic pressure", lambda p, m: pressure_variant(p)),
    ("rate damping", damping_variant),
    ("large-angle join", lambda p, m: join_variant(p)),
)


def run_ledger(problem: Problem, model: Model, multipliers: Mapping[str, float],
               file_hazard: Mapping[str, HazardMetric]) -> Ledger:
    """The ledger of ``problem`` (module docstring).

    Parameters
    ----------
    problem, model
        The study's problem and its built model (reused for the
        parameter-only variants).
    multipliers
        Parameter name -> value of the adverse case (the heuristic corner).
    file_hazard
        ``nominal`` and ``adverse`` -> the study's own hazard metric of the
        file's choice (not run again: the ledger's file column is the
        study's headline).
    """
    file_runs = {case: _bodies(file_hazard[case]) for case in CASES}
    entries = []
    for name, variant_of in LEDGER:
        choice, variant = variant_of(problem, model)
        file = Reading(choice, file_runs)
        if variant is None:
            entries.append(LedgerEntry(name, file, None, "not applicable: " + choice))
            continue
        if variant.entries:
            alt_problem = with_entries(problem, variant.entries)
            alt_model = build_model(alt_problem)
        else:
            alt_problem, alt_model = problem, model
        runs = _runs(alt_problem, alt_model, multipliers, variant.params)
        entries.append(LedgerEntry(name, file, Reading(variant.choice, runs), variant.reason))
    return Ledger(tuple(entries), dict(multipliers))


def corner_multipliers(names: tuple[str, ...], values: np.ndarray) -> dict[str, float]:
    """Name -> value of the heuristic corner's multipliers."""
    return {n: float(v) for n, v in zip(names, values, strict=True)}
