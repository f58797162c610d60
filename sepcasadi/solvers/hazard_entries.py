"""The hazard metric (grid form) as an :class:`~sepcasadi.solvers.formulation.EntryFamily`.

The worst-case NLP minimises the differentiable grid form of the hazard
metric (:mod:`sepcasadi.runtime.hazard_grid`): per strap-on, the minimum
of ``[c(t_release), c_k masked to the interval, c(t_clear)]``; over
strap-ons, the minimum of those. That is again a minimum of finitely many
smooth entries, so the active-entry multistart
(:mod:`sepcasadi.solvers.multistart`) applies unchanged. Layout: strap-on
``j`` owns the block ``j (n + 2) .. j (n + 2) + n + 1`` (``n`` output
times): first its release end, then its n samples, then its clear end.

Objectives. A sample entry is the clearance at one output time: the
evaluator's point Function (integrated only to that time), as for the
window metric; the NLP treats it as valid where it was active (its
validity, ``t_release <= t_k <= t_clear``, is re-checked at every optimum
by the multistart, which evaluates the masked values). An end entry is
``c`` interpolated at the event time (a function of theta through the
bracketing samples), differentiated through the whole history. One
Function serves both, ``q = [t, w_outputs, w_ends]``; a conditional with
short-circuit evaluation runs only the branch an entry needs.

``objective="clearance_at_clear_m"``: one entry per strap-on, its clear end.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import casadi as ca
import numpy as np

from sepcasadi.runtime.evaluator import Evaluator
from sepcasadi.runtime.hazard_grid import GridHazardMetric, hazard_function
from sepcasadi.solvers.formulation import EntryFamily, structurally_constant

OBJECTIVES = ("min_clearance_m", "clearance_at_clear_m")


def _hazard_outputs(metric: GridHazardMetric, Y: ca.MX, grid: np.ndarray) -> list[dict]:
    """``hazard_function`` outputs of each strap-on for the histories ``Y``."""
    n = len(grid)
    out = []
    for i_c, i_s, i_m in metric.rows:
        s = Y[i_s, :].T if i_s is not None else ca.MX.zeros(n)
        out.append(hazard_function(n)(t=ca.DM(grid), c=Y[i_c, :].T, s=s, m=Y[i_m, :].T))
    return out


def hazard_family(ev: Evaluator, strapons: Sequence[str] | None = None,
                  objective: str = "min_clearance_m", screen_points: int = 12,
                  labels: Mapping[str, str] | None = None) -> EntryFamily:
    """The entries of the grid hazard metric of ``strapons`` (default all).

    Parameters
    ----------
    ev
        The evaluator (its grid is the metric's sampling).
    strapons
        Strap-ons whose metric is minimised (the minimum over them).
    objective
        ``min_clearance_m`` (default) or ``clearance_at_clear_m``.
    screen_points
        Output times of the screening Function (values and Jacobian of the
        sample entries; 0: none).
    labels
        Short label of each clearance output (default its name).
    """
    if objective not in OBJECTIVES:
        raise ValueError(f"objective must be one of {OBJECTIVES}, not {objective!r}")
    metric = GridHazardMetric.of(ev.model, strapons)
    outputs, grid, n = metric.outputs, ev.grid, len(ev.grid)
    n_s, n_out = len(metric.strapons), len(metric.outputs)
    theta = ca.MX.sym("theta", len(ev.indices))
    haz = _hazard_outputs(metric, ev.history_function(outputs)(theta), grid)
    ends = ca.vertcat(*[ca.vertcat(h["entries"][0], h["entries"][-1]) for h in haz])
    q = ca.MX.sym("q", 1 + n_out + 2 * n_s)
    w_end = q[1 + n_out:]
    ends_fun = ca.Function("hazard_ends", [theta, q], [ca.dot(w_end, ends)])
    point = ev.point_function(outputs)
    point_fun = ca.Function("hazard_point", [theta, q], [point(theta, q[:1 + n_out])])
    value = ca.if_else(ca.sum1(w_end) > 0.5, ends_fun(theta, q), point_fun(theta, q), True)
    obj = ca.Function("hazard_entry", [theta, q], [value], ["theta", "q"], ["y"])

    rows, names, blocks = _layout(metric, haz, grid, objective, labels)
    values = ca.Function("hazard_entries", [theta], [ca.vertcat(*blocks)], ["theta"], ["c"])
    screen, screen_entries = None, ()
    if screen_points > 0 and objective == "min_clearance_m":
        pick = sorted({int(round(k)) for k in np.linspace(1, n - 1, min(screen_points, n - 1))})
        c_rows = [outputs[r[0]] for r in metric.rows]
        c_screen = ca.vec(ev.history_function(c_rows, pick)(theta))
        screen = ca.Function("screen", [theta], [c_screen, ca.jacobian(c_screen, theta)],
                             ["theta"], ["c", "jac"])
        screen_entries = tuple(j * (n + 2) + 1 + c for c in pick for j in range(n_s))
    return EntryFamily(objective=obj, values=values, q_table=np.array(rows),
                       constant=structurally_constant(values), labels=tuple(names),
                       screen=screen, screen_entries=screen_entries, outputs=outputs)


def _layout(metric: GridHazardMetric, haz: list[dict], grid: np.ndarray, objective: str,
            labels: Mapping[str, str] | None) -> tuple[list, list, list]:
    """Selectors, labels and value blocks of the entries (module docstring's layout)."""
    n_s, n_out = len(metric.strapons), len(metric.outputs)
    rows, names, blocks = [], [], []
    for j in range(n_s):
        i_c = metric.rows[j][0]
        head = (labels or {}).get(metric.outputs[i_c], metric.outputs[i_c])
        if objective == "clearance_at_clear_m":
            blocks.append(haz[j]["entries"][-1])
            rows.append(_q(0.0, n_out, n_s, end=2 * j + 1))
            names.append(f"{head} at clear")
            continue
        blocks.append(haz[j]["entries"])
        rows.append(_q(0.0, n_out, n_s, end=2 * j))
        names.append(f"{head} at release")
        for t in grid:
            rows.append(_q(float(t), n_out, n_s, output=i_c))
            names.append(f"{head} at t = {t:.4g} s")
        rows.append(_q(0.0, n_out, n_s, end=2 * j + 1))
        names.append(f"{head} at clear")
    return rows, names, blocks


def _q(t: float, n_out: int, n_s: int, output: int | None = None,
       end: int | None = None) -> np.ndarray:
    """Selector of one entry: time, one-hot output or one-hot end."""
    q = np.zeros(1 + n_out + 2 * n_s)
    q[0] = t
    if output is not None:
        q[1 + output] = 1.0
    if end is not None:
        q[1 + n_out + end] = 1.0
    return q


#: [s] past ``t_final``: the entry of a strap-on that never touches the core
NO_CONTACT_AFTER_S = 1.0


def contact_family(ev: Evaluator, strapons: Sequence[str] | None = None,
                   t_max: float | None = None) -> EntryFamily:
    """The first contact time with the core of each strap-on, as entries to minimise.

    Entry ``j`` is strap-on ``j``'s ``t_contact`` of
    :func:`~sepcasadi.runtime.hazard_grid.hazard_function`: the first zero of
    the chord through the samples of its clearance to the core that bracket
    its first sign change (differentiable in theta while that bracket holds),
    or ``t_final + NO_CONTACT_AFTER_S`` if it never touches. The minimum over
    the entries is the earliest first contact (grid form); minimising it
    with the active-entry multistart finds the earliest contact over a box.
    ``q_table`` is the identity (one selector per strap-on). ``t_max`` [s]:
    integrate only the output times up to it (a contact after it counts as
    none): a search for contacts earlier than ``t_max`` runs that much faster.
    """
    metric = GridHazardMetric.of(ev.model, strapons)
    cols = None if t_max is None else np.flatnonzero(ev.grid <= t_max)
    grid = ev.grid if cols is None else ev.grid[cols]
    if len(grid) < 2:
        raise ValueError(f"t_max = {t_max} s leaves fewer than two output times")
    theta = ca.MX.sym("theta", len(ev.indices))
    haz = _hazard_outputs(metric, ev.history_function(metric.outputs, cols)(theta), grid)
    late = float(ev.grid[-1]) + NO_CONTACT_AFTER_S
    times = ca.vertcat(*[ca.if_else(h["contact"] > 0.5, h["t_contact"], late) for h in haz])
    values = ca.Function("contact_entries", [theta], [times], ["theta"], ["c"])
    q = ca.MX.sym("q", len(metric.strapons))
    obj = ca.Function("contact_entry", [theta, q], [ca.dot(q, values(theta))], ["theta", "q"],
                      ["y"])
    return EntryFamily(objective=obj, values=values, q_table=np.eye(len(metric.strapons)),
                       constant=structurally_constant(values),
                       labels=tuple(f"{s}: first contact with the core"
                                    for s in metric.strapons), outputs=metric.outputs)
