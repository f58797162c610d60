"""The spring-design NLP over a finite set of scenarios (built here, solved by IPOPT).

Decision: the design ``x`` (physical units) through unit-box coordinates
``u in [0, 1]^n``, ``x = lower + u (upper - lower)``, plus one epigraph
variable ``t`` for the peak-force and max-margin objectives. For scenario
``w_s`` (a point of the uncertainty box) the clearance Function gives the
hazard metric's grid entries ``e(x, w_s)`` (the metric is their minimum,
:mod:`sepcasadi.runtime.hazard_grid`) and each strap-on's clearance when
clear ``a(x, w_s)``. The requirement ``min_e e >= r`` is posed as the
vector of constraints ``e(x, w_s) >= r`` (one per entry and scenario):
smooth wherever each entry is, so IPOPT sees the active entries through
their multipliers and no smoothing of the minimum (or active-set switching
by hand) is needed. Entries outside a strap-on's interval are a large
constant (never active); every clearance constraint is capped at
``CAP`` (scaled) so that their slacks stay of order one.

With a tip-off limit ``L`` [rad/s] each strap-on's tip-off rate ``q(x, w_s)``
(the clearance Function's third output) is bounded: ``-1 <= q / L <= 1``.

Objectives (``kind``):

- ``energy``: ``min E(x) / E_ref`` s.t. ``e >= r``, ``a >= r_clear``,
  ``F_i(x) <= F_max``;
- ``peak_force``: ``min t`` s.t. ``F_i(x) / F_ref <= t`` and the same;
- ``max_margin``: ``max t`` s.t. ``e >= t``, ``a >= r_clear``,
  ``F_i <= F_max`` and the budget (``E <= E_b`` or ``F_i <= F_b``; without
  one, the best margin the bounds allow: how an infeasible requirement is
  reported).

The required margin ``r`` is the solver's parameter, so one build serves a
trade curve. The semi-infinite requirement (every point of the box) is met
by scenario iteration outside this module (:mod:`sepcasadi.studies.design`).
Hessian: IPOPT's L-BFGS (second-order sensitivities through CVODES would
cost ``n`` gradients per iteration).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace
from typing import Any

import casadi as ca
import numpy as np

from sepcasadi.solvers.formulation import SUCCESS_STATUSES

DESIGN_IPOPT: dict[str, Any] = {
    "ipopt.print_level": 0,
    "ipopt.sb": "yes",
    "print_time": False,
    "ipopt.hessian_approximation": "limited-memory",
    # the objective is scaled to ~1 (energy or force over its value at the centre of
    # the bounds): 1e-5 is far below what the spring tolerances resolve
    "ipopt.tol": 1e-5,
    "ipopt.constr_viol_tol": 1e-6,
    "ipopt.acceptable_tol": 1e-3,
    "ipopt.acceptable_iter": 5,
    "ipopt.max_iter": 150,
    # warm starts sit on bounds (least stiffness, least stroke): IPOPT's default push
    # of 1e-2 into the interior moved such a start across the clearance cliff (a nose
    # swinging into the core's base) and the solve wandered for 150 iterations
    "ipopt.bound_push": 1e-6,
    "ipopt.bound_frac": 1e-6,
    "error_on_fail": False,
}
LENGTH_SCALE = 0.1  # [m] scale of clearances in the NLP (the margins are ~0.1 m)
#: Clearance constraints are capped at this (scaled) value: an entry outside its
#: strap-on's interval is 1e6 m, and a slack of 1e6 would dominate IPOPT's barrier
#: (measured: mu driven to 1e5, no convergence in 150 iterations).
CAP = 10.0
KINDS = ("energy", "peak_force", "max_margin")


@dataclass(frozen=True)
class DesignFunctions:
    """The design's CasADi Functions of the physical design ``x``.

    Attributes
    ----------
    clearance
        ``(x, w) -> (entries [m], at_clear [m][, tip-off rates [rad/s]])``, columns.
    energy
        ``x -> stored spring energy [J]``.
    forces
        ``x -> each spring's peak force [N]`` (column).
    lower, upper
        Bounds of ``x``.
    """

    clearance: ca.Function
    energy: ca.Function
    forces: ca.Function
    lower: np.ndarray
    upper: np.ndarray


@dataclass(frozen=True)
class DesignSolution:
    """One IPOPT solve of the design NLP."""

    x: np.ndarray
    t: float | None  # epigraph variable (peak force [N] or margin [m]), None for energy
    status: str
    success: bool
    infeasible: bool  # IPOPT detected local infeasibility, or ended violating constraints
    max_violation: float  # largest constraint violation at x (scaled units)
    iterations: int
    seconds: float
    attempts: tuple[str, ...] = ()  # every IPOPT run behind this solution, when several


@dataclass(frozen=True)
class DesignNLP:
    """The built NLP (module docstring); :meth:`solve` runs IPOPT."""

    kind: str
    solver: ca.Function
    lower: np.ndarray
    upper: np.ndarray
    lbg: np.ndarray
    ubg: np.ndarray
    n_scenarios: int
    force_ref: float
    options: dict[str, Any]

    def unit(self, x: np.ndarray) -> np.ndarray:
        """Unit-box coordinates of ``x`` (clipped into the bounds)."""
        return np.clip((np.asarray(x, dtype=float) - self.lower) / (self.upper - self.lower),
                       0.0, 1.0)

    def solve(self, x0: np.ndarray, required: float = 0.0, t0: float | None = None,
              box: tuple[np.ndarray, np.ndarray] | None = None) -> DesignSolution:
        """IPOPT from ``x0`` for required margin ``required`` [m] (not used by max_margin);
        ``box``: bounds of the unit-box coordinates inside [0, 1] (default [0, 1])."""
        n = len(self.lower)
        z0 = self.unit(x0)
        lbx, ubx = (np.zeros(n), np.ones(n)) if box is None else (
            np.asarray(box[0], float), np.asarray(box[1], float))
        z0 = np.clip(z0, lbx, ubx)
        if self.kind != "energy":
            z0 = np.append(z0, 0.0 if t0 is None else t0)
            lbx, ubx = np.append(lbx, -np.inf), np.append(ubx, np.inf)
        tic = time.perf_counter()
        res = self.solver(x0=z0, p=[required], lbx=lbx, ubx=ubx, lbg=self.lbg, ubg=self.ubg)
        seconds = time.perf_counter() - tic
        stats = self.solver.stats()
        z = np.array(res["x"]).ravel()
        g = np.array(res["g"]).ravel()
        viol = float(max(0.0, np.max(self.lbg - g, initial=0.0), np.max(g - self.ubg, initial=0.0)))
        status = str(stats.get("return_status", "unknown"))
        success = status in SUCCESS_STATUSES
        u = np.clip(z[:n], 0.0, 1.0)
        t = None if self.kind == "energy" else float(z[n]) * (
            self.force_ref if self.kind == "peak_force" else LENGTH_SCALE)
        return DesignSolution(
            x=self.lower + u * (self.upper - self.lower), t=t, status=status, success=success,
            infeasible=status == "Infeasible_Problem_Detected" or (not success and viol > 1e-5),
            max_violation=viol, iterations=int(stats.get("iter_count", -1)), seconds=seconds)


def trust_region_solve(nlp: DesignNLP, x0: np.ndarray, required: float = 0.0,
                       radius: float = 0.1, max_solves: int = 10) -> DesignSolution:
    """IPOPT in a box of half-width ``radius`` (unit coordinates) around ``x0``, moved
    to each solution and widened while the solves converge, halved when one fails.

    Why: the clearance can fall off a cliff within a fraction of the design
    range, and IPOPT's first (L-BFGS) steps from a far start cross it and
    stall on the other side. In a box small enough, the start's side of the
    cliff is all IPOPT sees. A solution is the problem's own (a KKT point of
    the full NLP, returned with IPOPT's status) only when it converged with no
    box side that is not a bound of the full problem active (within 1e-6);
    else the last converged box solution is returned with ``success`` False.
    """
    u = nlp.unit(x0)
    r = float(radius)
    last: DesignSolution | None = None
    seconds, iterations = 0.0, 0
    x = np.asarray(x0, dtype=float)
    for _ in range(max_solves):
        lo, hi = np.maximum(0.0, u - r), np.minimum(1.0, u + r)
        sol = nlp.solve(x, required, box=(lo, hi))
        seconds, iterations = seconds + sol.seconds, iterations + sol.iterations
        if not sol.success:
            r *= 0.5
            continue
        v = nlp.unit(sol.x)
        inner = ((lo > 0) & (v - lo < 1e-6)) | ((hi < 1) & (hi - v < 1e-6))
        if not inner.any():
            return replace(sol, seconds=seconds, iterations=iterations)
        last, u, x, r = sol, v, sol.x, min(2.0 * r, 1.0)
    if last is None:
        return replace(sol, seconds=seconds, iterations=iterations)
    return replace(last, status=f"trust region not converged in {max_solves} solves "
                   f"(last: {last.status})", success=False, seconds=seconds,
                   iterations=iterations)


class _Constraints:
    """Constraint rows with their bounds, in the order they are added."""

    def __init__(self) -> None:
        self.g: list[ca.MX] = []
        self.lbg: list[float] = []
        self.ubg: list[float] = []

    def add(self, expr: ca.MX, lo: float, hi: float) -> None:
        self.g.append(expr)
        self.lbg.extend([lo] * expr.size1())
        self.ubg.extend([hi] * expr.size1())


def _check_design_options(fun: DesignFunctions, kind: str, budget_energy: float | None,
                          budget_force: float | None, tipoff_limit: float | None) -> None:
    if kind not in KINDS:
        raise ValueError(f"kind must be one of {KINDS}, not {kind!r}")
    if budget_energy is not None and budget_force is not None:
        raise ValueError("give at most one of budget_energy, budget_force")
    if tipoff_limit is not None and fun.clearance.n_out() < 3:
        raise ValueError("a tip-off limit needs the clearance Function's tip-off output")


def _scenario_constraints(cons: _Constraints, fun: DesignFunctions, x: ca.MX,
                          scenarios: np.ndarray, floor: ca.MX, clear_required: float | None,
                          tipoff_limit: float | None) -> None:
    """Per scenario: every hazard entry above ``floor``, the clearance when clear, tip-off."""
    for w in np.atleast_2d(scenarios):
        entries, at_clear, *rates = fun.clearance(x, ca.DM(w))
        cons.add(ca.fmin((entries - floor) / LENGTH_SCALE, CAP), 0.0, np.inf)
        if clear_required is not None:
            cons.add((at_clear - clear_required) / LENGTH_SCALE, 0.0, np.inf)
        if tipoff_limit is not None:
            cons.add(rates[0] / tipoff_limit, -1.0, 1.0)


def build_design_nlp(fun: DesignFunctions, scenarios: np.ndarray, kind: str = "energy",
                     clear_required: float | None = None, force_limit: float | None = None,
                     budget_energy: float | None = None, budget_force: float | None = None,
                     energy_ref: float = 1.0, force_ref: float = 1.0,
                     ipopt_options: dict[str, Any] | None = None,
                     tipoff_limit: float | None = None) -> DesignNLP:
    """Build (do not solve) the design NLP over ``scenarios`` (rows: points ``w``).

    Parameters
    ----------
    fun
        The design's Functions.
    scenarios
        Points of the uncertainty box, shape (n_scenarios, n_w).
    kind
        ``energy``, ``peak_force`` or ``max_margin``.
    clear_required
        [m] required clearance when clear (None: no such constraint).
    force_limit
        [N] structural limit of each spring's force (None: none).
    budget_energy, budget_force
        max_margin: the budget ([J] or [N]; at most one; none: the largest
        margin the bounds allow).
    energy_ref, force_ref
        Scales of the energy and force terms (e.g. the paper design's).
    ipopt_options
        Merged over :data:`DESIGN_IPOPT`.
    tipoff_limit
        [rad/s] limit of each strap-on's tip-off rate (None: none; the
        clearance Function must then have its third output).
    """
    _check_design_options(fun, kind, budget_energy, budget_force, tipoff_limit)
    lower, upper = np.asarray(fun.lower, dtype=float), np.asarray(fun.upper, dtype=float)
    u = ca.MX.sym("u", len(lower))
    x = ca.DM(lower) + u * ca.DM(upper - lower)
    t = ca.MX.sym("t") if kind != "energy" else None
    r = ca.MX.sym("r")
    cons = _Constraints()
    _scenario_constraints(cons, fun, x, scenarios, t * LENGTH_SCALE if kind == "max_margin" else r,
                          clear_required, tipoff_limit)
    forces = fun.forces(x)
    if force_limit is not None:
        cons.add(forces / force_limit, -np.inf, 1.0)
    if kind == "peak_force":
        cons.add(forces / force_ref - t, -np.inf, 0.0)
        f = t
    elif kind == "max_margin":
        if budget_energy is not None:
            cons.add(fun.energy(x) / budget_energy, -np.inf, 1.0)
        elif budget_force is not None:
            cons.add(forces / budget_force, -np.inf, 1.0)
        f = -t
    else:
        f = fun.energy(x) / energy_ref
    z = u if t is None else ca.vertcat(u, t)
    opts = {**DESIGN_IPOPT, **(ipopt_options or {})}
    solver = ca.nlpsol("design", "ipopt", {"x": z, "p": r, "f": f, "g": ca.vertcat(*cons.g)},
                       opts)
    lbg, ubg = cons.lbg, cons.ubg
    return DesignNLP(kind, solver, lower, upper, np.array(lbg), np.array(ubg),
                     len(np.atleast_2d(scenarios)), force_ref, opts)
