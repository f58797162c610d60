"""The robustness margin of the worst-case study: continuation probes on the hazard family.

:func:`margin_of` defines ``W(s)``, the worst case of the grid hazard
metric of every strap-on (``min_clearance_m``, the minimum over strap-ons)
in the box widened to ``s``, and hands it to
:func:`~sepcasadi.solvers.continuation.continuation_margin`. Each probe is
a multistart warm-started from the worst points found before (scaled to the
new box), the heuristic direction at ``s`` and the linearised worst corner
(if one of those starts already collides, that point is the probe's
collision and no search runs: one point proves it; likewise IPOPT stops at
its first colliding iterate);
a collision-free probe must have converged and its worst point must
re-simulate with :func:`~sepcasadi.runtime.simulate.simulate` at tight
tolerance. :func:`margin_ends` re-simulates both ends of the bracket.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from sepcasadi.errors import IntegrationError, NumericalFailure
from sepcasadi.problem.schema import Problem, Simulation
from sepcasadi.runtime.evaluator import Evaluator
from sepcasadi.runtime.hazard import hazard_metric
from sepcasadi.runtime.progress import Progress
from sepcasadi.runtime.simulate import Simulator
from sepcasadi.solvers.box import UncertainBox
from sepcasadi.solvers.continuation import ContinuationMargin, Probe, continuation_margin
from sepcasadi.solvers.formulation import EntryFamily, WorstCaseNLP, build_worst_case_nlp
from sepcasadi.solvers.margin import INTEGRATION_FAILED, MarginStep
from sepcasadi.solvers.multistart import SearchResult, Start, multistart, screen_starts
from sepcasadi.studies.worst_case_result import MarginEnd, WorstCaseOptions

#: IPOPT settings of the margin's probes over the study's: a probe needs "collision
#: or not" and a converged search, and the worst points of the paper problem are
#: vertices, where IPOPT sits at the acceptable level for its default 15 iterations
#: before it stops (measured: 19 of a probe's ~20 iterations per start).
MARGIN_IPOPT = {"ipopt.acceptable_iter": 3}
#: [m] a probe's IPOPT stops at the first iterate below this: a collision is proven
#: by one point, its depth is not needed (None: descend to the optimum).
MARGIN_STOP_BELOW: float | None = 0.0


@dataclass
class MarginProber:
    """``s -> Probe`` with warm starts (the points of earlier probes, scaled to the box)."""

    family: EntryFamily
    nlp: WorstCaseNLP
    box: UncertainBox
    direction: np.ndarray  # heuristic sign pattern of the aero entries
    opts: WorstCaseOptions
    accurate: tuple[Simulation, Simulator] | None = None  # None: no re-simulation (toys)
    ev: Evaluator | None = None
    pool: list[tuple[float, np.ndarray]] = field(default_factory=list)  # (s, theta)

    def __post_init__(self) -> None:
        th, q = ca.MX.sym("theta", len(self.box)), ca.MX.sym("q", self.family.q_table.shape[1])
        self._grad = ca.Function("entry_gradient", [th, q],
                                 [ca.gradient(self.family.objective(th, q), th)])
        self._aero = np.array([k == "aero" for k in self.box.kinds])

    def scaled(self, s: float, s_prev: float, theta: np.ndarray, b: UncertainBox) -> np.ndarray:
        """``theta`` of box(s_prev) mapped radially into box(s) (aero entries)."""
        ratio = s / s_prev if s_prev > 0 else 1.0
        return b.clip(np.where(self._aero, 1.0 + ratio * (theta - 1.0), theta))

    def slope(self, s: float, res: SearchResult) -> float:
        """Envelope estimate of dW/ds at the worst point."""
        return self._slope_at(s, res.best.theta, res.best.entry)

    def _slope_at(self, s: float, theta: np.ndarray, entry: int) -> float:
        g = np.array(self._grad(theta, self.family.q_table[entry])).ravel()
        return float(np.sum(np.where(self._aero, g * (theta - 1.0) / max(s, 1e-12), 0.0)))

    def _colliding_start(self, s: float, starts: list[Start]) -> Probe | None:
        """A start that already collides proves the collision at ``s``: no search needed.

        The starts are evaluated in one mapped call; NumericalFailure (a run that
        cannot be integrated) propagates, as it would from the search's first step.
        """
        pts = np.array([st.theta for st in starts])
        values = self.family.evaluate_many(pts, self.opts.threads)
        k, e = np.unravel_index(int(np.argmin(values)), values.shape)
        value = float(values[k, e])
        if value > 0.0:
            return None
        theta = pts[k]
        self.pool.append((s, theta))
        step = MarginStep(s, value, theta, True, False,
                          f"the start {starts[k].label} collides ({value:.5g} m): no search "
                          "needed", value, self.family.labels[e], value, "collision")
        return Probe(step, self._slope_at(s, theta, int(e)))

    def __call__(self, s: float) -> Probe:
        b = self.box.widened(s, self.opts.allow_sign_change)
        starts = [Start(self.scaled(s, sp, th, b), f"warm from s = {sp:.4g}")
                  for sp, th in sorted(self.pool, key=lambda st: abs(st[0] - s))[:2]]
        starts.append(Start(b.clip(np.where(self._aero, 1.0 + s * self.direction, b.center)),
                            "heuristic direction"))
        starts += screen_starts(self.family, b, b.center, 1)
        try:
            hit = self._colliding_start(s, starts)
            if hit is not None:
                return hit
            res = multistart(self.nlp, self.family, b, starts, stop_below=0.0, polish=False)
        except NumericalFailure as exc:
            step = MarginStep(s, -np.inf, b.center, True, False, f"the search failed: {exc}",
                              reason=INTEGRATION_FAILED)
            return Probe(step, float("nan"))
        best = res.best
        self.pool.append((s, best.theta))
        note = (f"NLP from {len(res.starts)} warm starts, {res.n_at_best} converged at the "
                "best: " + "; ".join(f"{r.start.label} {r.value:.5g} ({r.status})"
                                     for r in res.starts))
        collision = best.value <= 0.0
        step = MarginStep(s, best.value, best.theta, collision, res.n_at_best > 0, note,
                          best.value, self.family.labels[best.entry], best.value,
                          "collision" if collision else "")
        if not collision and self.accurate is not None and self.ev is not None:
            try:
                self.accurate[1](self.ev.p_of(best.theta))
            except IntegrationError as exc:
                step = MarginStep(s, best.value, best.theta, True, step.converged,
                                  f"{note}; its re-simulation failed: {exc}",
                                  reason=INTEGRATION_FAILED)
        return Probe(step, self.slope(s, res))


def margin_of(problem: Problem, ev: Evaluator, box: UncertainBox, opts: WorstCaseOptions,
              search: tuple[EntryFamily, WorstCaseNLP, np.ndarray],
              start: tuple[float, np.ndarray, SearchResult],
              accurate: tuple[Simulation, Simulator], progress: Progress) -> ContinuationMargin:
    """The margin by continuation (module docstring).

    ``search`` is the all-strap-on hazard family, its NLP and the heuristic
    point; ``start`` the nominal metric, the study's worst point at the
    problem's own fraction, and its search (the first probe, not repeated).
    """
    family, _, theta_h = search
    nominal_value, theta_w, res = start
    nlp = build_worst_case_nlp(family.objective, box, family.q_table[0],
                               ipopt_options={**MARGIN_IPOPT, **(opts.ipopt or {})},
                               stop_below=MARGIN_STOP_BELOW)
    prober = MarginProber(family, nlp, box, np.sign(np.round(theta_h - 1.0, 9)), opts, accurate, ev)
    s0 = problem.uncertainty.aero_fraction
    first = None
    if res is not None:
        prober.pool.append((s0, theta_w))
        collision = res.best.value <= 0.0
        step = MarginStep(s0, res.best.value, theta_w, collision, res.n_at_best > 0,
                          "the study's own worst case", res.best.value,
                          family.labels[res.best.entry], res.best.value,
                          "collision" if collision else "")
        first = Probe(step, prober.slope(s0, res))
    return continuation_margin(prober, nominal_value, s0, opts.s_max, opts.margin_tolerance,
                               progress=progress, start=first)


def margin_ends(margin: ContinuationMargin, ev: Evaluator,
                simulator: Simulator) -> tuple[MarginEnd, ...]:
    """Both ends of the bracket re-simulated at tight tolerance (a failure is noted)."""
    ends = []
    for key, step in (("at_margin", margin.at_margin), ("at_collision", margin.at_collision)):
        if step is None or step.theta.size == 0:
            continue
        try:
            traj = simulator(ev.p_of(step.theta))
            ends.append(MarginEnd(key, step, traj, hazard=hazard_metric(traj)))
        except IntegrationError as exc:
            ends.append(MarginEnd(key, step, None, str(exc)))
    return tuple(ends)
