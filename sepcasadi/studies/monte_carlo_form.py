"""The most probable failure point of every failure mode (FORM), from the dispersions.

Standard normal space. Every random dispersion entry ``j`` is the image of
one standard normal number ``u_j`` (the same ``z`` as
:meth:`~sepcasadi.studies.dispersion.DispersionPlan.shifted_samples`):
a normal entry truncated to ``[a, b]`` (in sigmas) is
``d = mean + sigma Phi^-1(Phi(a) + Phi(u) (Phi(b) - Phi(a)))``, a uniform
one ``low + (high - low) Phi(u)``; fixed entries and entries without spread
do not enter ``u``. :func:`standard_normal_map` writes this map in CasADi
(``Phi^-1`` through ``erfinv``), so the chain rule runs through it; the
numbers of :class:`DispersionPlan` (``scipy.stats.truncnorm``) are its
independent check. Beyond about ``|u| = 7`` the ``erfinv`` form loses
digits (``2 q - 1`` rounds towards -1 or 1); inside a 3-sigma truncation
it agrees with scipy to about 1e-10 (tested).

Failure modes (:func:`failure_modes`), as the one verdict counts them
(:mod:`sepcasadi.studies.monte_carlo_verdict`): per strap-on, ``core:<s>``
with ``g = grid_min_clearance(s) - requirement_m`` (the hazard metric of
:mod:`sepcasadi.runtime.hazard_grid`: below the requirement or in contact
with the core); per pair of strap-ons, ``pair_before_clear:<a>-<b>`` with
``g`` the pair's clearance minimum from the start until both are clear
(the same grid function, the window ending at the later clear time). Each
``g(u)`` is one CasADi Function through the integrator, so IPOPT gets exact
derivatives (CVODES sensitivities; :mod:`sepcasadi.solvers.form`).

Windows. The minimum over the entries mixes failure modes of different
physics (the spring-release plateau, a nose swinging past the core's base),
and the plateau, smallest at nominal, is not where failure is likely: the
linearised index ``g_k(0) / |grad g_k(0)|`` of every entry (one forward
sensitivity run) picks the windows in time around its lowest local minima
(:func:`scan_windows`), and FORM runs in each; the mode's design point is
the one with the smallest beta.

Starts (multistart), per window: the first Hasofer-Lind step from the
nominal point (``u1 = -g(0) grad g(0) / |grad g(0)|^2``, the design point of
the linearised limit state), and two plain Monte Carlo samples: those
nearest failure inside the window, or those furthest along the
Hasofer-Lind direction when no sample has its minimum there.

Verification. The design point is re-simulated at tight tolerance and its
hazard metric (:func:`~sepcasadi.runtime.hazard.hazard_metric`, the exact
non-smooth one) evaluated; when it is off the limit state by more than
``tol_m`` (1 mm) a secant search along the ray through ``u*`` puts it back
on the limit state of the exact metric, and ``beta`` is reported from that
point (``beta_nlp`` keeps the NLP's value).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np
from scipy.special import ndtr
from scipy.stats import norm

from sepcasadi import names
from sepcasadi.errors import CompileError
from sepcasadi.model.model import Model
from sepcasadi.problem.schema import Problem
from sepcasadi.runtime.evaluator import Evaluator, make_evaluator
from sepcasadi.runtime.hazard import hazard_metric
from sepcasadi.runtime.hazard_grid import GridHazardMetric, hazard_function
from sepcasadi.runtime.settings import IntegratorSettings, use_compiled
from sepcasadi.runtime.simulate import Simulator, make_simulator, output_grid
from sepcasadi.solvers.form import FormSolution, build_form_nlp, solve_form
from sepcasadi.studies.dispersion import DispersionPlan
from sepcasadi.studies.monte_carlo_verdict import strapon_pairs
from sepcasadi.studies.worst_case import accurate_simulation

CORE_MODE = "core"
PAIR_MODE = "pair_before_clear"


@dataclass(frozen=True)
class FailureMode:
    """One failure mode: ``core`` of one strap-on, or ``pair_before_clear`` of two."""

    kind: str
    strapons: tuple[str, ...]

    @property
    def name(self) -> str:
        """``core:<s>`` or ``pair_before_clear:<a>-<b>``."""
        return f"{self.kind}:{'-'.join(self.strapons)}"


@dataclass(frozen=True)
class FormMode:
    """The FORM result of one mode (module docstring); lengths [m], times [s].

    ``beta`` and ``u`` are of the verified point (on the exact metric's limit
    state within ``tol_m`` when ``verified``); ``values`` its physical
    parameters (by name); ``parts`` and ``t_s`` the active entry there.
    """

    mode: FailureMode
    windows: tuple[tuple[Window, FormSolution], ...]  # every window tried, its solution
    beta_nlp: float | None
    beta: float | None
    u: np.ndarray | None  # over every dispersion entry (0 where not random)
    values: dict[str, float] | None
    g_exact_m: float | None  # g of the exact metric at the reported point
    verified: bool
    parts: tuple[str, ...] | None
    t_s: float | None
    verify_runs: int
    unreachable: bool
    g_closest_m: float | None  # unreachable: the smallest g found (> 0)
    message: str

    @property
    def p_form(self) -> float | None:
        """``Phi(-beta)`` (None: no design point)."""
        return None if self.beta is None else float(norm.cdf(-self.beta))


@dataclass(frozen=True)
class FormStudy:
    """Every mode's FORM result, and the dispersion entries' labels for ``u``."""

    modes: tuple[FormMode, ...]
    entry_labels: tuple[str, ...]
    random_entries: np.ndarray  # mask over the entries

    @property
    def design_points(self) -> list[FormMode]:
        """The modes with a design point (converged), smallest beta first."""
        return sorted((m for m in self.modes if m.beta is not None), key=lambda m: m.beta)


def failure_modes(model: Model) -> tuple[FailureMode, ...]:
    """``core`` per strap-on, then ``pair_before_clear`` per pair with a clearance output."""
    s = model.strapon_names
    return (tuple(FailureMode(CORE_MODE, (n,)) for n in s)
            + tuple(FailureMode(PAIR_MODE, (s[a], s[b])) for a, b in strapon_pairs(model)))


def _phi(u: ca.SX) -> ca.SX:
    return 0.5 * (1.0 + ca.erf(u / math.sqrt(2.0)))


def _phi_inv(q: ca.SX) -> ca.SX:
    """``Phi^-1(q)``: CasADi's erfinv (errors up to 2e-6, measured) and one Newton step on erf."""
    y = 2.0 * q - 1.0
    x = ca.erfinv(y)
    x = x - (ca.erf(x) - y) / (2.0 / math.sqrt(math.pi) * ca.exp(-x * x))
    return math.sqrt(2.0) * x


def standard_normal_map(plan: DispersionPlan) -> ca.Function:
    """``u`` (one per random entry, :attr:`DispersionPlan.random_entries`) -> parameter
    values (one per ``plan.names``), as a CasADi Function (module docstring)."""
    mask = plan.random_entries
    u = ca.SX.sym("u", int(mask.sum()))
    devs: list[ca.SX | float] = []
    k = 0
    for j, e in enumerate(plan.entries):
        if not mask[j]:
            devs.append(float(e.mean if e.distribution == "normal" else
                              e.low if e.distribution == "uniform" else e.value))
            continue
        phi = _phi(u[k])
        k += 1
        if e.distribution == "normal":
            pa, pb = ndtr(-e.truncate_sigma), ndtr(e.truncate_sigma)
            devs.append(e.mean + float(e.sigma) * _phi_inv(pa + phi * (pb - pa)))
        else:
            devs.append(e.low + (e.high - e.low) * phi)
    out = []
    for i, j in enumerate(plan.entry_of):
        d = plan.scale[i] * devs[j]
        out.append(plan.nominal[i] * (1.0 + d) if plan.entries[j].relative
                   else plan.nominal[i] + d)
    return ca.Function("u_to_values", [u], [ca.vertcat(*out)], ["u"], ["values"])


def values_of(plan: DispersionPlan, u: np.ndarray) -> np.ndarray:
    """Parameter values at ``u`` (over the random entries) by the plan's own numbers."""
    z = np.zeros(len(plan.entries))
    z[plan.random_entries] = u
    return plan.values(plan.deviations_of(ndtr(z[None, :])))[0]


def mode_outputs(model: Model) -> tuple[str, ...]:
    """Outputs every mode's ``g`` reads: the hazard rows, then the pair clearances."""
    base = GridHazardMetric.of(model).outputs
    pairs = tuple(names.clearance(model.strapon_names[a], model.strapon_names[b])
                  for a, b in strapon_pairs(model))
    return base + pairs


def mode_entries(ev: Evaluator, mode: FailureMode, u_map: ca.Function,
                 requirement_m: float) -> ca.Function:
    """``u -> (g entries, their times)`` of one mode through the integrator; [m], [s].

    The entries are those of :func:`~sepcasadi.runtime.hazard_grid.hazard_function`
    (release end, masked samples, clear end) minus the requirement; the
    mode's ``g`` is their minimum (module docstring).
    """
    outs = mode_outputs(ev.model)
    u = ca.MX.sym("u", u_map.size1_in(0))
    Y = ev.history_function(outs)(u_map(u))
    grid = ca.DM(ev.grid)
    n = len(ev.grid)
    row = outs.index

    def margin(s: str) -> ca.MX:
        return Y[row(names.output(s, "clear_margin")), :].T

    if mode.kind == CORE_MODE:
        s = mode.strapons[0]
        stroke = names.output(s, "spring_stroke_left")
        sl = Y[row(stroke), :].T if stroke in outs else ca.MX.zeros(n)
        h = hazard_function(n)(t=grid, c=Y[row(names.clearance(s)), :].T, s=sl, m=margin(s))
        e = h["entries"] - requirement_m
    else:
        a, b = mode.strapons
        h = hazard_function(n)(t=grid, c=Y[row(names.clearance(a, b)), :].T,
                               s=ca.MX.zeros(n), m=ca.fmin(margin(a), margin(b)))
        e = h["entries"]
    return ca.Function(f"entries_{mode.kind}", [u], [e, h["times"]], ["u"], ["g", "t"])


def mode_g(entries: ca.Function, window: tuple[int, int] | None = None) -> ca.Function:
    """``g(u)``: the minimum of the entries ``window[0] .. window[1]-1`` (None: all)."""
    u = entries.mx_in(0)
    e = entries(u)[0]
    lo, hi = window or (0, e.shape[0])
    return ca.Function("g", [u], [ca.mmin(e[lo:hi])], ["u"], ["g"])


@dataclass(frozen=True)
class Window:
    """A time window of a mode's entries and its linearised reliability index at nominal."""

    lo: int
    hi: int
    t_s: float  # time of the entry with the smallest linear index
    t_range: tuple[float, float]  # times of the first and last entry [s]
    beta_linear: float
    u0: np.ndarray  # the Hasofer-Lind step of that entry from the nominal point


def scan_windows(entries: ca.Function, half_width: int = 20, keep: int = 2,
                 ratio: float = 3.0) -> list[Window]:
    """Windows around the local minima of the entries' linearised index at ``u = 0``.

    The linearised index of entry ``k`` is ``g_k(0) / |grad g_k(0)|`` (the
    distance to its tangent limit state; one forward-sensitivity run gives
    every entry's gradient). The ``keep`` lowest local minima within
    ``ratio`` times the lowest become windows of ``+- half_width`` entries:
    a failure mode of the exact metric (the spring-release plateau, a nose
    swinging past the core's base, ...) is one such window.
    """
    u = entries.mx_in(0)
    e, t = entries(u)
    jac = ca.Function("entries_jac", [u], [e, t, ca.jacobian(e, u)])
    g0, t0, J = (np.array(x) for x in jac(np.zeros(u.shape[0])))
    g0, t0 = g0.ravel(), t0.ravel()
    nrm = np.linalg.norm(J, axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        b = np.where((g0 < 1e5) & (nrm > 0), g0 / nrm, np.inf)
    b = np.where(g0 <= 0, 0.0, b)
    finite = np.isfinite(b)
    if not finite.any():
        return []
    pad = np.inf
    left = np.concatenate([[pad], b[:-1]])
    right = np.concatenate([b[1:], [pad]])
    minima = np.flatnonzero(finite & (b <= left) & (b <= right))
    minima = minima[np.argsort(b[minima])]
    best = b[minima[0]]
    out: list[Window] = []
    for k in minima:
        if len(out) >= keep or b[k] > ratio * max(best, 1e-9):
            break
        if any(w.lo <= k < w.hi for w in out):
            continue
        step = -g0[k] * J[k] / max(nrm[k] ** 2, 1e-300)
        lo, hi = max(0, int(k) - half_width), min(len(b), int(k) + half_width + 1)
        live = t0[lo:hi][g0[lo:hi] < 1e5]  # the entries inside the mode's interval
        out.append(Window(lo, hi, float(t0[k]), (float(live.min()), float(live.max())),
                          float(b[k]), step))
    return out


def _exact_g(sim: Simulator, model: Model, plan: DispersionPlan, mode: FailureMode,
             u: np.ndarray, requirement_m: float) -> tuple[float, tuple[str, ...], float]:
    """``g`` of the exact hazard metric at ``u``, its active parts and time."""
    p = model.params.nominal()
    p[list(plan.indices)] = values_of(plan, u)
    traj = sim(p)
    hm = hazard_metric(traj)
    if mode.kind == CORE_MODE:
        b = hm.body(mode.strapons[0])
        return b.min_clearance_m - requirement_m, tuple(b.parts), b.t_min_clearance_s
    a, b2 = (hm.body(s) for s in mode.strapons)
    t_end = max(x.t_clear_s if x.t_clear_s is not None else math.inf for x in (a, b2))
    c = np.asarray(traj[names.clearance(*mode.strapons)])
    inside = traj.t <= t_end
    k = int(np.argmin(np.where(inside, c, np.inf)))
    return float(c[k]), ("pair",), float(traj.t[k])


def _verify(sim: Simulator, model: Model, plan: DispersionPlan, mode: FailureMode,
            u: np.ndarray, requirement_m: float, tol_m: float, steps: int = 8
            ) -> tuple[np.ndarray, float, tuple[str, ...], float, int]:
    """Put ``u`` on the exact limit state along its ray (secant); the point, g, parts, t, runs."""
    g1, parts, t = _exact_g(sim, model, plan, mode, u, requirement_m)
    runs = 1
    beta = float(np.linalg.norm(u))
    if abs(g1) <= tol_m or beta == 0.0:
        return u, g1, parts, t, runs
    e = u / beta
    s0, s1 = beta, beta * (1.0 + (0.02 if g1 > 0 else -0.02))
    g0 = g1
    g1, parts, t = _exact_g(sim, model, plan, mode, s1 * e, requirement_m)
    runs += 1
    for _ in range(steps):
        if abs(g1) <= tol_m or g1 == g0:
            break
        s0, s1, g0 = s1, max(s1 - g1 * (s1 - s0) / (g1 - g0), 0.0), g1
        g1, parts, t = _exact_g(sim, model, plan, mode, s1 * e, requirement_m)
        runs += 1
    return s1 * e, g1, parts, t, runs


def _starts(window: Window, plain: PlainSamples | None, mode: FailureMode, n_samples: int = 2
            ) -> list[tuple[str, np.ndarray]]:
    """The window's Hasofer-Lind step, and the plain samples nearest failure inside it
    (smallest minimum clearance there) or, when no sample has its minimum inside the
    window, the samples furthest along the Hasofer-Lind direction."""
    starts = [("hasofer-lind step from nominal", window.u0)]
    if plain is None:
        return starts
    ok = np.array([], dtype=int)
    if mode.kind == CORE_MODE:
        j = plain.strapons.index(mode.strapons[0])
        c, t = plain.clearance[:, j], plain.t_clearance[:, j]
        lo, hi = window.t_range
        with np.errstate(invalid="ignore"):
            ok = np.flatnonzero(np.isfinite(c) & (t >= lo) & (t <= hi))
    if ok.size:
        pick = ok[np.argsort(c[ok])][:n_samples]
        how = "nearest failure in the window"
    else:
        d = window.u0 / max(float(np.linalg.norm(window.u0)), 1e-300)
        pick = np.argsort(-(plain.z @ d))[:n_samples]
        how = "furthest along the Hasofer-Lind direction"
    for i in pick:
        starts.append((f"plain sample {int(plain.index[i])} ({how})", plain.z[i]))
    return starts


@dataclass(frozen=True)
class PlainSamples:
    """What the starts need of a plain run: ``z`` over the random entries, per strap-on
    (columns ``strapons``) the hazard minimum clearance [m] and its time [s]."""

    index: np.ndarray
    z: np.ndarray
    strapons: tuple[str, ...]
    clearance: np.ndarray
    t_clearance: np.ndarray


def run_form(problem: Problem, model: Model, plan: DispersionPlan,
             plain: PlainSamples | None = None, settings: IntegratorSettings | None = None,
             tol_m: float = 1e-3, modes: tuple[FailureMode, ...] | None = None,
             ipopt_options: dict[str, Any] | None = None,
             compiled: bool | None = None) -> FormStudy:
    """FORM of every failure mode (module docstring).

    Parameters
    ----------
    problem, model, plan
        The problem, its model and dispersion plan.
    plain
        The plain samples, for the starts (None: the Hasofer-Lind steps only).
    settings
        Integrator settings of the NLP (default :meth:`IntegratorSettings.search`).
    tol_m
        How far the verified point may lie off the exact limit state [m].
    modes
        Default :func:`failure_modes`.
    compiled
        Run the NLP's integrator on compiled C (None: as ``simulation.compiled``
        says; a failed compile falls back to the VM).
    """
    req = problem.dispersions.requirement_m
    ev = _evaluator(problem, model, plan, settings, compiled)
    u_map = standard_normal_map(plan)
    sim = make_simulator(model, accurate_simulation(problem.simulation, 1e-9))
    mask = plan.random_entries
    out = []
    for mode in modes or failure_modes(model):
        entries = mode_entries(ev, mode, u_map, req)
        tried = []
        for w in scan_windows(entries):
            nlp = build_form_nlp(mode_g(entries, (w.lo, w.hi)), ipopt_options=ipopt_options)
            tried.append((w, solve_form(nlp, _starts(w, plain, mode))))
        out.append(_mode_result(sim, model, plan, mode, tried, req, tol_m, mask))
    return FormStudy(tuple(out), tuple(_entry_labels(plan)), mask)


def _evaluator(problem: Problem, model: Model, plan: DispersionPlan,
               settings: IntegratorSettings | None, compiled: bool | None) -> Evaluator:
    """Compiled C when asked (None: ``simulation.compiled``) and a compiler works, else the VM."""
    grid = output_grid(problem.simulation)
    if use_compiled(problem.simulation.compiled) if compiled is None else compiled:
        try:
            return make_evaluator(model, grid, plan.names, settings, backend="compiled",
                                  outputs=mode_outputs(model))
        except CompileError:
            pass
    return make_evaluator(model, grid, plan.names, settings, backend="vm")


def _mode_result(sim: Simulator, model: Model, plan: DispersionPlan, mode: FailureMode,
                 tried: list[tuple[Window, FormSolution]], req: float, tol_m: float,
                 mask: np.ndarray) -> FormMode:
    done = [(w, s) for w, s in tried if s.converged]
    if not done:
        closest = [s.g_closest for _, s in tried if s.g_closest is not None]
        unreachable = all(s.unreachable for _, s in tried)
        g_c = min(closest) if closest else None
        msg = ("unreachable inside the truncation: the smallest g found is "
               f"{g_c:.4g} m" if unreachable and g_c is not None else
               "no failure direction: g does not vary with the dispersions" if not tried else
               "IPOPT did not converge from any start: no design point (numerical failure)")
        return FormMode(mode, tuple(tried), None, None, None, None, None, False, None, None,
                        0, unreachable, g_c, msg)
    w, sol = min(done, key=lambda ws: ws[1].beta)
    u, g_ex, parts, t, runs = _verify(sim, model, plan, mode, sol.u, req, tol_m)
    verified = abs(g_ex) <= tol_m
    full = np.zeros(len(plan.entries))
    full[mask] = u
    vals = dict(zip(plan.names, map(float, values_of(plan, u)), strict=True))
    msg = ("on the limit state of the exact metric within "
           f"{tol_m * 1e3:g} mm" if verified else
           f"not verified: the exact metric is {g_ex:.4g} m off the limit state at the end of "
           "the line search")
    return FormMode(mode, tuple(tried), sol.beta, float(np.linalg.norm(u)) if verified else None,
                    full, vals, g_ex, verified, parts, t, runs, False, None, msg)


def _entry_labels(plan: DispersionPlan) -> list[str]:
    """One label per entry: its first parameter (a group: '+ k more')."""
    out = []
    for k, e in enumerate(plan.entries):
        more = plan.entry_of.count(k) - 1
        out.append(e.parameters[0] + (f" + {more} more" if more else ""))
    return out
