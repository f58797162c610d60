"""FORM by NLP: the most probable failure point of a limit state ``g(u) <= 0``.

In the standard normal space ``u`` (independent N(0, 1) coordinates) the
most probable failure point, the design point, is the failure point nearest
the origin::

    minimise   |u|^2
    subject to g(u) <= 0,   -bound <= u <= bound

solved by IPOPT with the exact derivatives CasADi gives of ``g`` (a CasADi
Function, so AD through whatever it contains: an integrator, a hazard
metric); the Hessian is IPOPT's limited-memory approximation (``g`` may hold
an integrator, whose second derivatives cost more than they help). The
reliability index is ``beta = |u*|`` and the first-order estimate
``Phi(-beta)`` (exact for a linear ``g``).

Several starts (multistart) guard against local solutions: the best
converged one (smallest ``beta``) is the answer. When no start converges,
a second NLP minimises ``g`` itself over the box: if its minimum is above
zero the mode is *unreachable* (no failure inside the bound; its closest
approach ``g_closest`` is reported); otherwise the FORM NLP failed
numerically and the solution says so (``converged`` False), never giving a
beta. ``bound`` caps ``|u_i|`` (default 8: ``Phi(-8)`` is 6e-16, beyond
anything a sampled estimate can resolve).

Building is separate from solving (:func:`build_form_nlp`,
:func:`solve_form`), so the formulation is testable without IPOPT running.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np
from scipy.stats import norm

#: IPOPT settings of both NLPs (quiet; limited-memory Hessian; see module)
IPOPT_DEFAULTS: dict[str, Any] = {
    "ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes",
    "ipopt.hessian_approximation": "limited-memory", "ipopt.max_iter": 100,
    "ipopt.tol": 1e-8, "ipopt.constr_viol_tol": 1e-7,
}


@dataclass(frozen=True)
class FormNLP:
    """The two NLPs of one limit state (see module); no IPOPT run yet."""

    g: ca.Function  # u (n, 1) -> g (1, 1)
    form: ca.Function  # nlpsol: min |u|^2 s.t. g <= 0
    closest: ca.Function  # nlpsol: min g over the box
    bound: float

    @property
    def n(self) -> int:
        """Dimension of ``u``."""
        return int(self.g.size1_in(0))


@dataclass(frozen=True)
class FormRun:
    """One IPOPT run of the FORM NLP from one start."""

    label: str
    u: np.ndarray
    g: float
    success: bool  # IPOPT's own verdict
    status: str
    iterations: int

    @property
    def beta(self) -> float:
        """``|u|``."""
        return float(np.linalg.norm(self.u))


@dataclass(frozen=True)
class FormSolution:
    """The design point of one limit state, or why there is none (see module).

    ``converged``: some start reached a Karush-Kuhn-Tucker point on the
    limit state (``g <= tol_g``); then ``u``, ``beta`` and ``p_form`` are
    that start's. ``unreachable``: no failure inside the box, ``g_closest``
    the smallest ``g`` found. Neither: the NLP failed numerically (``u``,
    ``beta`` and ``p_form`` None).
    """

    converged: bool
    unreachable: bool
    u: np.ndarray | None
    g: float | None
    g_closest: float | None
    runs: tuple[FormRun, ...]
    best_start: str | None

    @property
    def beta(self) -> float | None:
        """``|u*|`` (None: no design point)."""
        return None if self.u is None else float(np.linalg.norm(self.u))

    @property
    def p_form(self) -> float | None:
        """``Phi(-beta)`` (None: no design point)."""
        return None if self.u is None else float(norm.cdf(-self.beta))


def build_form_nlp(g: ca.Function, bound: float = 8.0,
                   ipopt_options: dict[str, Any] | None = None) -> FormNLP:
    """The FORM NLP and the closest-approach NLP of ``g`` (one input ``u``, one scalar out)."""
    if g.n_in() != 1 or g.size1_in(0) < 1 or g.numel_out(0) != 1:
        raise ValueError("g must map one vector u to one scalar")
    opts = {**IPOPT_DEFAULTS, **(ipopt_options or {})}
    u = ca.MX.sym("u", g.size1_in(0))
    gu = g(u)
    form = ca.nlpsol("form", "ipopt", {"x": u, "f": ca.dot(u, u), "g": gu}, opts)
    closest = ca.nlpsol("form_closest", "ipopt", {"x": u, "f": gu}, opts)
    return FormNLP(g, form, closest, float(bound))


def _g(nlp: FormNLP, u: np.ndarray) -> float:
    return float(nlp.g(ca.DM(u)))


def solve_form(nlp: FormNLP, starts: Sequence[tuple[str, np.ndarray]],
               tol_g: float = 1e-6) -> FormSolution:
    """Run the FORM NLP from every start; the best converged design point (module).

    Parameters
    ----------
    nlp
        :func:`build_form_nlp`.
    starts
        ``(label, u0)`` pairs (clipped to the box).
    tol_g
        Largest ``g`` at a solution accepted as on the limit state.
    """
    if not starts:
        raise ValueError("solve_form needs at least one start")
    b = nlp.bound
    runs: list[FormRun] = []
    for label, u0 in starts:
        x0 = np.clip(np.asarray(u0, dtype=float), -b, b)
        try:
            sol = nlp.form(x0=x0, lbx=-b, ubx=b, lbg=-np.inf, ubg=0.0)
            st = nlp.form.stats()
            u = np.array(sol["x"]).ravel()
            runs.append(FormRun(label, u, _g(nlp, u), bool(st["success"]),
                                str(st["return_status"]), int(st["iter_count"])))
        except RuntimeError as exc:  # an evaluation error inside IPOPT
            runs.append(FormRun(label, x0, float("nan"), False, f"error: {exc}", 0))
    good = [r for r in runs if r.success and np.isfinite(r.g) and r.g <= tol_g]
    if good:
        best = min(good, key=lambda r: r.beta)
        return FormSolution(True, False, best.u, best.g, min(r.g for r in good), tuple(runs),
                            best.label)
    finite = [r for r in runs if np.isfinite(r.g)]
    x0 = min(finite, key=lambda r: r.g).u if finite else np.zeros(nlp.n)
    try:
        sol = nlp.closest(x0=x0, lbx=-b, ubx=b)
        g_min = float(sol["f"])
        if not nlp.closest.stats()["success"]:
            g_min = min([g_min, *(r.g for r in finite)])
            return FormSolution(False, False, None, None, g_min, tuple(runs), None)
    except RuntimeError:
        return FormSolution(False, False, None, None, None, tuple(runs), None)
    g_min = min([g_min, *(r.g for r in finite)])
    return FormSolution(False, g_min > tol_g, None, None, g_min, tuple(runs), None)
