"""The worst-case NLP: minimise one smooth entry of a min over the box.

The metric is a minimum over finitely many smooth entries (the clearance of
each strap-on at each output time of the window; each clearance is itself a
minimum over stations, resolved inside the model):

    g(theta) = min_e  c_e(theta),        worst case = min_{theta in box} g(theta).

This is a min-min, and ``min_theta min_e c_e = min_e min_theta c_e``: the
worst case is the worst over entries of each entry's own worst case. No
epigraph is needed (that is for a min-max) and no smoothing: the NLP built
here minimises ONE entry ``c_e``, selected by the parameter ``q`` of the
solver, which is smooth wherever the entry is (a station switch inside an
entry is a concave kink of a minimum, which a descent method does not stall
on). :mod:`sepcasadi.solvers.multistart` decides which entries to solve: start
from the active one, re-solve from the optimum whenever another entry is
lower there (each switch strictly lowers ``g``, so it terminates), and add
entries whose linearised worst case could undercut the best found. The
result is exactly ``g`` at a point where one entry is active; the
alternative of a soft-min ``-mu log sum exp(-c_e / mu)`` would underestimate
``g`` by up to ``mu log(n_entries)`` (7 mm for mu = 1 mm and 400 entries)
and shift the optimum, and would need this polishing step anyway.

Decision variables are unit-box coordinates ``u in [0, 1]^n``,
``theta = lower + u * span``, with ``lower`` and ``span`` solver parameters,
so one solver serves every box (the margin widens it) and parameters of any
magnitude are equally scaled for IPOPT. The Hessian is IPOPT's L-BFGS
approximation (second-order sensitivities through CVODES would cost about
``n`` gradients per iteration).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np

from sepcasadi.errors import NumericalFailure
from sepcasadi.runtime.progress import Bar
from sepcasadi.solvers.box import UncertainBox

#: IPOPT settings of the search (overridable per build).
DEFAULT_IPOPT: dict[str, Any] = {
    "ipopt.print_level": 0,
    "ipopt.sb": "yes",
    "print_time": False,
    "ipopt.hessian_approximation": "limited-memory",
    "ipopt.tol": 1e-6,
    "ipopt.acceptable_tol": 1e-4,
    "ipopt.max_iter": 100,
    # starts are often corners: push them less far inside (measured on the paper
    # problem: 20 % fewer iterations over 6 starts than IPOPT's 1e-2)
    "ipopt.bound_push": 1e-3,
    "ipopt.bound_frac": 1e-3,
    "error_on_fail": False,
}

SUCCESS_STATUSES = ("Solve_Succeeded", "Solved_To_Acceptable_Level")


@dataclass(frozen=True)
class EntryFamily:
    """Finitely many smooth entries ``c_e(theta)``; the metric is their minimum.

    Attributes
    ----------
    objective
        ``(theta, q) -> c_e(theta)`` for ``q = q_table[e]``: the NLP objective.
    values
        ``theta -> all entries`` as a column (n_entries, 1).
    q_table
        Solver parameter selecting each entry, shape (n_entries, n_q).
    constant
        Entries that structurally do not depend on theta (never optimised;
        their minimum is a floor of the metric), shape (n_entries,).
    labels
        Description of each entry (for reports).
    screen, screen_entries
        Optional ``theta -> (values, jacobian)`` of a subset of entries
        (``screen_entries``), to screen entries by their linearised worst case.
    outputs
        Names of the outputs the columns ``1..`` of ``q_table`` weight (empty
        for a family that is not built on an evaluator).
    """

    objective: ca.Function
    values: ca.Function
    q_table: np.ndarray
    constant: np.ndarray
    labels: tuple[str, ...]
    screen: ca.Function | None = None
    screen_entries: tuple[int, ...] = ()
    outputs: tuple[str, ...] = ()

    @property
    def n_entries(self) -> int:
        """Number of entries."""
        return len(self.q_table)

    def evaluate(self, theta: np.ndarray) -> np.ndarray:
        """All entries at ``theta``, shape (n_entries,).

        Raises
        ------
        NumericalFailure
            The integrator failed at ``theta``.
        """
        try:
            return np.array(self.values(ca.DM(np.asarray(theta, dtype=float)))).ravel()
        except RuntimeError as exc:
            raise NumericalFailure(f"evaluation at {np.round(theta, 6).tolist()} failed: "
                                   f"{_last_line(exc)}") from None

    def evaluate_many(self, thetas: np.ndarray, threads: int = 2, chunk: int = 64,
                      bar: Bar | None = None, failed: float | None = None) -> np.ndarray:
        """All entries at each row of ``thetas``, shape (n_points, n_entries).

        Evaluates ``values.map(chunk, "thread", threads)`` block by block,
        advancing ``bar`` by the points of each block. A point where the
        integrator fails raises NumericalFailure, or with ``failed`` given
        gets that value in every entry.
        """
        thetas = np.atleast_2d(np.asarray(thetas, dtype=float))
        out = np.empty((len(thetas), self.n_entries))
        mapped: dict[int, ca.Function] = {}
        for start in range(0, len(thetas), chunk):
            block = thetas[start:start + chunk]
            n = len(block)
            if n not in mapped:
                mapped[n] = (self.values.map(n, "thread", threads) if threads > 1
                             else self.values.map(n))
            try:
                out[start:start + n] = np.array(mapped[n](ca.DM(block.T))).T
            except RuntimeError:  # point by point: find the one that fails
                for k, theta in enumerate(block):
                    out[start + k] = self._evaluate_or(theta, failed)
            if bar is not None:
                bar.update(n)
        return out

    def _evaluate_or(self, theta: np.ndarray, failed: float | None) -> np.ndarray:
        try:
            return self.evaluate(theta)
        except NumericalFailure:
            if failed is None:
                raise
            return np.full(self.n_entries, failed)


def _last_line(exc: BaseException) -> str:
    lines = [ln for ln in str(exc).splitlines() if ln.strip()]
    return lines[-1] if lines else type(exc).__name__


def structurally_constant(values: ca.Function) -> np.ndarray:
    """Entries of ``values(theta)`` whose Jacobian row is structurally zero."""
    nnz = np.zeros(values.size1_out(0), dtype=int)
    for r in values.jac_sparsity(0, 0).row():
        nnz[r] += 1
    return nnz == 0


@dataclass(frozen=True)
class LocalSolution:
    """One IPOPT solve of one entry."""

    theta: np.ndarray
    value: float  # IPOPT's objective: the entry's value at theta
    status: str
    success: bool
    iterations: int
    lam_theta: np.ndarray  # bound multipliers in theta units (< 0 lower, > 0 upper active)
    seconds: float
    evaluations: dict[str, int] = field(default_factory=dict)


@dataclass(frozen=True)
class WorstCaseNLP:
    """The IPOPT problem ``min_u c_e(lower + u span)``, ``0 <= u <= 1`` (built, not solved).

    Attributes
    ----------
    nlp
        CasADi NLP dict: ``x`` (u), ``p`` ([lower, span, q]), ``f``.
    solver
        The ``nlpsol`` Function (IPOPT).
    box
        The box the default bounds and parameters refer to.
    lbx, ubx
        Bounds of u (fixed entries of the box have ``lbx = ubx = 0``).
    x0
        Default start in u (the box's nominal point).
    p
        Default solver parameters for ``q0``.
    options
        Options given to ``nlpsol``.
    callback
        The :class:`StopBelow` iteration callback, if any (held: the solver refers
        to it).
    """

    nlp: dict[str, ca.MX]
    solver: ca.Function
    box: UncertainBox
    lbx: np.ndarray
    ubx: np.ndarray
    x0: np.ndarray
    p: np.ndarray
    options: dict[str, Any]
    callback: Any = None

    def parameters(self, box: UncertainBox, q: np.ndarray) -> np.ndarray:
        """Solver parameter vector for ``box`` and entry selector ``q``."""
        return np.concatenate([box.lower, box.upper - box.lower, np.asarray(q, dtype=float)])

    def solve(self, theta0: np.ndarray | None = None, q: np.ndarray | None = None,
              box: UncertainBox | None = None) -> LocalSolution:
        """Run IPOPT from ``theta0`` (default nominal) for entry ``q`` (default ``q0``)."""
        box = self.box if box is None else box
        p = self.p if q is None and box is self.box else self.parameters(
            box, self.p[2 * len(box):] if q is None else q)
        span = box.upper - box.lower
        fixed = span <= 0
        u0 = self.x0 if theta0 is None else box.unit(box.clip(theta0))
        u0 = np.where(fixed, 0.0, u0)
        ubx = np.where(fixed, 0.0, 1.0)
        tic = time.perf_counter()
        res = self.solver(x0=u0, p=p, lbx=np.zeros(len(box)), ubx=ubx)
        seconds = time.perf_counter() - tic
        stats = self.solver.stats()
        u = np.clip(np.array(res["x"]).ravel(), 0.0, ubx)
        lam_u = np.array(res["lam_x"]).ravel()
        lam = np.where(fixed, 0.0, lam_u / np.where(fixed, 1.0, span))
        status = str(stats.get("return_status", "unknown"))
        return LocalSolution(
            theta=box.lower + u * span,
            value=float(res["f"]),
            status=status,
            success=bool(stats.get("success", False)) or status in SUCCESS_STATUSES,
            iterations=int(stats.get("iter_count", -1)),
            lam_theta=lam,
            seconds=seconds,
            evaluations={k: int(v) for k, v in stats.items()
                         if k.startswith("n_call_") and isinstance(v, int | float)},
        )


class StopBelow(ca.Callback):
    """IPOPT iteration callback: stop as soon as the objective is below ``threshold``.

    The iterate is a point of the box whose entry is below the threshold: for a
    search that only needs to know whether such a point exists (the margin's
    probes, threshold 0: a collision), the rest of the descent is wasted. IPOPT
    then returns ``User_Requested_Stop`` (not a success) at that point.
    """

    def __init__(self, nx: int, n_par: int, threshold: float) -> None:
        ca.Callback.__init__(self)
        self.nx, self.n_par, self.threshold = nx, n_par, float(threshold)
        self.construct("stop_below", {})

    def get_n_in(self) -> int:
        """The nlpsol outputs."""
        return ca.nlpsol_n_out()

    def get_n_out(self) -> int:
        """One flag."""
        return 1

    def get_name_in(self, i: int) -> str:
        """Named as nlpsol's outputs."""
        return ca.nlpsol_out(i)

    def get_name_out(self, i: int) -> str:
        """Non-zero: stop."""
        return "ret"

    def get_sparsity_in(self, i: int) -> ca.Sparsity:
        """Dense x, f, lam_x, lam_p; no constraints."""
        name = ca.nlpsol_out(i)
        if name == "f":
            return ca.Sparsity.dense(1)
        if name in ("x", "lam_x"):
            return ca.Sparsity.dense(self.nx)
        if name == "lam_p":
            return ca.Sparsity.dense(self.n_par)
        return ca.Sparsity(0, 0)

    def eval(self, arg: list) -> list:
        """1 if the objective is below the threshold."""
        return [1.0 if float(arg[1]) < self.threshold else 0.0]


def build_worst_case_nlp(objective: ca.Function, box: UncertainBox,
                         q0: np.ndarray | None = None,
                         theta0: np.ndarray | None = None,
                         ipopt_options: dict[str, Any] | None = None,
                         stop_below: float | None = None) -> WorstCaseNLP:
    """Build (do not solve) the NLP minimising ``objective(theta, q)`` over ``box``.

    Parameters
    ----------
    objective
        ``(theta, q) -> scalar``; any CasADi Function (a shooting Function,
        or a toy in tests).
    box
        The uncertainty box (default bounds).
    q0
        Default entry selector (zeros).
    theta0
        Default start (the box's nominal point, clipped into the box).
    ipopt_options
        Merged over :data:`DEFAULT_IPOPT`.
    stop_below
        Stop IPOPT at the first iterate whose objective is below this
        (:class:`StopBelow`); None: run to convergence.
    """
    n = len(box)
    nq = objective.size1_in(1)
    u = ca.MX.sym("u", n)
    par = ca.MX.sym("par", 2 * n + nq)
    lower, span, q = par[:n], par[n:2 * n], par[2 * n:]
    f = objective(lower + u * span, q)
    nlp = {"x": u, "p": par, "f": f}
    opts = {**DEFAULT_IPOPT, **(ipopt_options or {})}
    callback = None if stop_below is None else StopBelow(n, 2 * n + nq, stop_below)
    solver = ca.nlpsol("worst_case", "ipopt", nlp,
                       opts if callback is None else {**opts, "iteration_callback": callback})
    q0 = np.zeros(nq) if q0 is None else np.asarray(q0, dtype=float)
    start = box.clip(box.nominal if theta0 is None else theta0)
    fixed = ~box.varying
    return WorstCaseNLP(
        nlp=nlp, solver=solver, box=box,
        lbx=np.zeros(n), ubx=np.where(fixed, 0.0, 1.0),
        x0=np.where(fixed, 0.0, box.unit(start)),
        p=np.concatenate([box.lower, box.upper - box.lower, q0]),
        options=opts, callback=callback,
    )
