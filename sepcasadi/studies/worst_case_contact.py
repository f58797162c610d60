"""The worst case's second objective on the floor: the earliest first contact over the box.

When the nominal case collides already, or the box minimum of the
clearance reaches the floor (the bodies' axes cross, ``-(R_core +
R_strapon)``, the ``floor_m`` of the definitions), the clearance has
nothing left to resolve. The question that remains is how early a strap-on
can hit the core: ``T(theta)``, the earliest first contact with the core
over the strap-ons, in its grid form
(:func:`~sepcasadi.solvers.hazard_entries.contact_family`: the zero of the
chord through the samples bracketing the clearance's first sign change).

Method: ``T`` at every point the study's checks evaluated (the corners and
the Latin-hypercube sample, regenerated from the same definitions) and at
the nominal, heuristic and worst points, in batch; the ``N_STARTS`` earliest
distinct points start the active-entry multistart (IPOPT,
:func:`~sepcasadi.solvers.multistart.multistart`) on ``T``'s entries,
integrated only to just after the latest start's contact (the search only
goes earlier). The
earliest found is re-simulated at tight tolerance and
:func:`~sepcasadi.runtime.hazard.hazard_metric`'s ``t_first_failure_s``
there must agree with the search within ``tolerance_s`` (one output
interval: the chord zero and the refined zero lie in the same interval when
the first contact is a sampled sign change); otherwise the earliest
contact is reported unverified, with its reason, and ``t_s`` is None. A
failure-class contact between two strap-ons before both are clear is not in
``T``; if one comes first at the point the two times disagree and the
check says so.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sepcasadi.errors import IntegrationError, NumericalFailure
from sepcasadi.runtime.hazard import HazardMetric, hazard_metric
from sepcasadi.runtime.simulate import Simulator
from sepcasadi.solvers.box import UncertainBox
from sepcasadi.solvers.formulation import EntryFamily, build_worst_case_nlp
from sepcasadi.solvers.hazard_entries import contact_family
from sepcasadi.solvers.multistart import SearchResult, Start, multistart

N_STARTS = 3  # earliest distinct evaluated points that start IPOPT


@dataclass(frozen=True)
class EarliestContact:
    """The earliest first contact with the core found over the box, and its check."""

    t_s: float | None  # hazard_metric's t_first_failure_s at theta (None: not verified)
    search_t_s: float  # the grid form at search settings
    theta: np.ndarray
    strapon: str  # whose contact it is (the active entry)
    verified: bool
    tolerance_s: float  # allowed |search_t_s - t_first_failure_s|
    note: str
    search: SearchResult
    n_points: int  # points evaluated before the multistart
    by_point: dict[str, float | None]  # earliest contact (grid) at the named points [s]
    hazard: HazardMetric | None  # of the accurate re-simulation at theta


def _earliest(family: EntryFamily, points: np.ndarray, threads: int) -> np.ndarray:
    """``T`` at each point (NaN where the integrator fails)."""
    return family.evaluate_many(points, threads, failed=np.nan).min(axis=1)


def _starts(points: np.ndarray, t: np.ndarray, labels: list[str], box: UncertainBox) -> list:
    order = [k for k in np.argsort(t, kind="stable") if np.isfinite(t[k])]
    starts: list[Start] = []
    seen: set[tuple] = set()
    for k in order:
        key = tuple(np.round(box.unit(points[k]), 9))
        if key not in seen:
            seen.add(key)
            starts.append(Start(points[k], labels[k]))
        if len(starts) >= N_STARTS:
            break
    return starts


def earliest_contact(ev, box: UncertainBox, named: dict[str, np.ndarray],
                     clouds: dict[str, np.ndarray], simulator: Simulator, threads: int = 2,
                     ipopt: dict | None = None) -> EarliestContact:
    """The earliest first contact with the core over ``box`` (module docstring).

    Parameters
    ----------
    ev
        The search's evaluator (its grid and settings).
    box
        The uncertainty box.
    named
        Single points by name (nominal, heuristic, worst).
    clouds
        Point sets by name (corners, samples), rows of theta.
    simulator
        The tight-tolerance simulator of the verification.
    threads, ipopt
        Threads of the batch evaluation; IPOPT options.
    """
    family = contact_family(ev)
    names_, rows = list(named), [np.asarray(v, dtype=float) for v in named.values()]
    for label, pts in clouds.items():
        names_ += [f"{label} {i}" for i in range(len(pts))]
        rows += list(np.atleast_2d(pts))
    points = np.array(rows)
    t = _earliest(family, points, threads)
    late = float(ev.grid[-1])
    by_point = {k: (float(t[i]) if t[i] <= late else None) for i, k in enumerate(named)}
    starts = _starts(points, t, names_, box)
    if starts and t[names_.index(starts[-1].label)] <= late:
        # the search only goes earlier: integrate to just after the latest start's contact
        t_cut = float(t[names_.index(starts[-1].label)]) + 2.0 * float(np.max(np.diff(ev.grid)))
        family = contact_family(ev, t_max=min(t_cut, late))
    nlp = build_worst_case_nlp(family.objective, box, family.q_table[0], ipopt_options=ipopt)
    search = multistart(nlp, family, box, starts, tolerance=1e-6)
    best = search.best
    strapon = family.labels[best.entry].split(":")[0]
    tol = float(np.max(np.diff(ev.grid)))
    common = dict(search_t_s=best.value, theta=best.theta, strapon=strapon, tolerance_s=tol,
                  search=search, n_points=len(points), by_point=by_point)
    if best.value > late:
        return EarliestContact(None, verified=False, hazard=None, note="no contact with the "
                               "core anywhere the search looked", **common)
    try:
        traj = simulator(ev.p_of(best.theta))
    except IntegrationError as exc:
        raise NumericalFailure(f"re-simulation of the earliest contact: {exc}") from None
    hz = hazard_metric(traj)
    t_ver = hz.t_first_failure_s
    ok = t_ver is not None and abs(t_ver - best.value) <= tol
    note = ("" if ok else "not verified: the accurate re-simulation's first failure is "
            + ("none" if t_ver is None else f"at {t_ver:.4f} s ({hz.reason})")
            + f", the search's {best.value:.4f} s (more than {tol:g} s apart)")
    return EarliestContact(t_ver if ok else None, verified=ok, hazard=hz, note=note, **common)
