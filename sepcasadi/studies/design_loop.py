"""Scenario iteration: design NLP over the scenarios, worst case at its design, repeat.

See :mod:`sepcasadi.studies.design` for why it terminates and what its
certificate is.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from sepcasadi.runtime.progress import Progress
from sepcasadi.solvers.box import UncertainBox
from sepcasadi.solvers.design_nlp import (
    DesignNLP,
    DesignSolution,
    build_design_nlp,
    trust_region_solve,
)
from sepcasadi.studies.design_result import DesignOptions, DesignStep
from sepcasadi.studies.design_setup import TIPOFF_LENGTH, DesignSetup
from sepcasadi.studies.design_worst import WorstAtDesign, WorstOptions, worst_at

FEASIBLE_VIOLATION = 1e-6  # scaled constraint violation of an accepted NLP end point
#: IPOPT settings of the second attempt (see _solve)
CAUTIOUS = {"ipopt.limited_memory_initialization": "constant",
            "ipopt.limited_memory_init_val": 100.0}


@dataclass(frozen=True)
class LoopOutcome:
    """Where scenario iteration ended."""

    feasible: bool  # certified: the worst case at x meets the requirement
    reason: str
    x: np.ndarray
    margin: float | None  # max_margin: the certified margin [m]
    worst: WorstAtDesign | None
    scenarios: tuple[np.ndarray, ...]
    steps: tuple[DesignStep, ...]
    infeasible: bool = False  # the NLP found no design within the bounds

    def replace_x(self, x: np.ndarray) -> LoopOutcome:
        """The same outcome at another design (the best-margin one of an infeasible case)."""
        return replace(self, x=np.asarray(x, float).copy())


@dataclass(frozen=True)
class Loop:
    """What scenario iteration needs, fixed for a study."""

    setup: DesignSetup
    kind: str
    tolerance: float
    worst_options: WorstOptions
    max_scenarios: int
    energy_ref: float
    force_ref: float
    ipopt: dict | None
    progress: Progress
    #: [rad/s] the NLP's tip-off limit: the requirement's, lowered by a verified
    #: shortfall (:func:`sepcasadi.studies.design._polished`); None: no limit
    tipoff_limit: float | None = None

    @classmethod
    def of(cls, setup: DesignSetup, opts: DesignOptions, progress: Progress) -> Loop:
        """The loop of ``setup.design`` with the study's options."""
        d = setup.design
        mid = 0.5 * (setup.functions.lower + setup.functions.upper)
        energy_ref = max(float(setup.functions.energy(mid)), 1e-12)
        force_ref = max(float(np.max(np.array(setup.functions.forces(mid)))), 1e-12)
        return cls(setup, d.objective, opts.tolerance, opts.worst, d.max_scenarios,
                   energy_ref, force_ref, opts.ipopt, progress, setup.tipoff_limit)

    def build(self, scenarios: Sequence[np.ndarray], extra: dict | None = None) -> DesignNLP:
        """The design NLP over ``scenarios`` (``extra``: further IPOPT options)."""
        d = self.setup.design
        req = d.requirements
        budget = d.budget
        return build_design_nlp(
            self.setup.functions, np.array(scenarios).reshape(len(scenarios), -1), self.kind,
            req.clearance_at_clear_m, req.peak_spring_force,
            budget.energy if budget else None, budget.peak_spring_force if budget else None,
            self.energy_ref, self.force_ref, {**(self.ipopt or {}), **(extra or {})},
            self.tipoff_limit)

    def worst(self, x: np.ndarray, known: Sequence[np.ndarray],
              target: float) -> WorstAtDesign:
        """The worst case at ``x`` against ``target`` (the requirement-equivalent margin,
        :func:`~sepcasadi.studies.design_worst.worst_at`); without an uncertainty
        box, the nominal value."""
        if self.setup.box.names:
            return worst_at(self.setup, x, known, self.worst_options, target)
        value = margin_at(self, x, [np.zeros(0)], target)
        return WorstAtDesign(value, np.zeros(0), 0, 0, None, 0.0)

    def solver_info(self, out: LoopOutcome) -> dict:
        """The solvers and their statuses (summary.json ``solver``)."""
        return {"design_nlp": "ipopt (L-BFGS Hessian), single shooting through CVODES "
                              "with forward sensitivities",
                "worst_case": "multistart IPOPT on the hazard entries, from nominal, the "
                              "scenarios, the best sample and corner, linearised corners",
                "rounds": len(out.steps),
                "nlp_statuses": [s.nlp_status for s in out.steps],
                "nlp_iterations": [s.nlp_iterations for s in out.steps],
                "tolerance_m": self.tolerance}


def _objective(kind: str, setup: DesignSetup, x: np.ndarray, t: float | None) -> float:
    if kind == "energy":
        return float(setup.functions.energy(x))
    return float(t)


def _seen(w: np.ndarray, scenarios: Sequence[np.ndarray]) -> bool:
    return any(np.allclose(w, s, rtol=0, atol=1e-9) for s in scenarios)


def margin_at(loop: Loop, x: np.ndarray, scenarios: Sequence[np.ndarray],
              target: float) -> float:
    """Grid metric of design ``x``: its least entry over ``scenarios`` [m], the
    clearance when clear shifted by ``target - clearance_at_clear_m`` if required,
    the tip-off rates shifted as in :func:`~sepcasadi.studies.design_setup.worst_case_family`
    (against the NLP's limit) if limited."""
    fun = loop.setup.functions
    r_clear = loop.setup.design.requirements.clearance_at_clear_m
    lim = loop.tipoff_limit
    worst = np.inf
    for w in scenarios:
        entries, at_clear, *rates = (np.array(v).ravel()
                                     for v in fun.clearance(x, np.reshape(w, (-1, 1))))
        worst = min(worst, float(entries.min()))
        if r_clear is not None:
            worst = min(worst, float(at_clear.min()) - r_clear + target)
        if lim is not None and rates and rates[0].size:
            worst = min(worst, target
                        + (lim - float(np.abs(rates[0]).max())) * TIPOFF_LENGTH / lim)
    return worst


def start_point(loop: Loop, required: float, x_prev: np.ndarray,
                scenarios: Sequence[np.ndarray],
                n_sample: int = 16) -> tuple[np.ndarray, float | None]:
    """A start of the design NLP: the best of a few candidate designs.

    Candidates: the previous design, the centre, the corners of the design
    box (up to 6 variables) and a Latin-hypercube sample. The clearance can
    fall off a cliff (a nose swinging into the core's base: 0.14 m to
    -0.2 m over a fifth of the stiffness range), and IPOPT started on the
    wrong side of it wanders (measured: 90-150 iterations); so start from
    the candidate that meets every requirement with the least objective,
    or else from the one with the largest margin within the force limits.
    Returns the start and, if it meets every requirement (max_margin: the
    limits), its margin over the scenarios (else None).
    """
    fun = loop.setup.functions
    lo, hi = fun.lower, fun.upper
    space = UncertainBox(loop.setup.variables, lo, hi, 0.5 * (lo + hi),
                         ("design",) * len(lo))
    cands = [np.clip(x_prev, lo, hi), space.nominal.copy()]
    if len(lo) <= 6:
        cands += list(space.corners())
    cands += list(space.latin_hypercube(n_sample, 0))
    req = loop.setup.design.requirements
    d = loop.setup.design
    best, best_key, best_ok = cands[0], None, None
    for x in cands:
        forces = np.array(fun.forces(x)).ravel()
        limit = min(v for v in (req.peak_spring_force,
                                d.budget.peak_spring_force if d.budget else None,
                                np.inf) if v is not None)
        energy = float(fun.energy(x))
        within = forces.max() <= limit and (d.budget is None or d.budget.energy is None
                                            or energy <= d.budget.energy)
        margin = margin_at(loop, x, scenarios, required)
        if loop.kind == "max_margin":
            ok = within
            key = (not within, -margin)
        else:
            ok = within and margin >= required
            key = (False, energy if loop.kind == "energy" else forces.max()) if ok \
                else (True, float(not within), -margin)
        if best_key is None or key < best_key:
            best, best_key, best_ok = x, key, margin if ok else None
    return np.asarray(best, dtype=float), best_ok


def _usable(sol: DesignSolution) -> bool:
    return sol.success or sol.max_violation <= FEASIBLE_VIOLATION


def _key(loop: Loop, sol: DesignSolution) -> float:
    """What the NLP minimises, of a solution (to pick the best of several)."""
    if loop.kind == "max_margin":
        return -float(sol.t)
    return _objective(loop.kind, loop.setup, sol.x, sol.t)


def _solve(loop: Loop, scen: Sequence[np.ndarray], required: float, x_prev: np.ndarray,
           warm: bool) -> DesignSolution:
    """The design NLP until IPOPT converges: from ``x_prev`` if ``warm``, from
    :func:`start_point` (default, then :data:`CAUTIOUS` settings), then
    :func:`~sepcasadi.solvers.design_nlp.trust_region_solve` from each. If none
    converges, the best feasible end point (not shown optimal), else, if the start
    meets every requirement, the start (feasible, not shown optimal): a failed solve
    is no proof of infeasibility."""
    nlp = loop.build(scen)
    tried: list[DesignSolution] = []

    def attempts():
        if warm:
            yield lambda: nlp.solve(x_prev, required)
        x0, margin = start_point(loop, required, x_prev, scen)
        starts.append((x0, margin))
        yield lambda: nlp.solve(x0, required)
        # L-BFGS starts from a unit Hessian: its first steps can cross the clearance
        # cliff (measured: from a feasible start to 1 m of penetration in one step);
        # a stiffer initial Hessian takes shorter first steps, a trust region shorter
        # still (the costliest: several solves; measured 12-66 s on the paper problem)
        yield lambda: loop.build(scen, CAUTIOUS).solve(x0, required)
        if warm:
            yield lambda: trust_region_solve(nlp, x_prev, required)
        yield lambda: trust_region_solve(nlp, x0, required)

    starts: list[tuple[np.ndarray, float | None]] = []
    names = iter(["warm"] * warm + ["best start", "best start, cautious"]
                 + ["warm, trust region"] * warm + ["best start, trust region"])
    log: list[str] = []
    tic = time.perf_counter()

    def done(sol: DesignSolution, status: str | None = None) -> DesignSolution:
        return replace(sol, status=status or sol.status, attempts=tuple(log),
                       seconds=time.perf_counter() - tic,
                       iterations=sum(s.iterations for s in tried))

    for attempt in attempts():
        sol = attempt()
        tried.append(sol)
        log.append(f"{next(names)}: {sol.status} ({sol.iterations} iterations, "
                   f"{sol.seconds:.1f} s)")
        if sol.success:
            return done(sol)
    usable = [s for s in tried if _usable(s)]
    if usable:
        best = min(usable, key=lambda s: _key(loop, s))
        return done(best, f"{best.status}; best feasible end point of {len(tried)} attempts")
    x0, margin = starts[-1]
    sol = next((s for s in tried if s.infeasible), tried[-1])
    if margin is None:
        return done(sol)
    return done(DesignSolution(x0, margin if loop.kind == "max_margin" else
                               (float(np.max(np.array(loop.setup.functions.forces(x0))))
                                if loop.kind == "peak_force" else None),
                               "", False, False, 0.0, 0, 0.0),
                f"{sol.status}; the feasible start kept")


def robust_loop(loop: Loop, required: float, x0: np.ndarray,
                scenarios: Sequence[np.ndarray], warm: bool = False) -> LoopOutcome:
    """Scenario iteration from ``x0`` over the starting ``scenarios`` (module);
    ``warm``: ``x0`` is a good start (a neighbouring design), tried first."""
    scen = [np.asarray(w, dtype=float) for w in scenarios]
    steps: list[DesignStep] = []
    x = np.asarray(x0, dtype=float)
    bar = loop.progress.task("design rounds", loop.max_scenarios)
    try:
        while len(scen) <= loop.max_scenarios:
            sol = _solve(loop, scen, required, x, warm=warm or bool(steps))
            if not _usable(sol):
                why = ("IPOPT: locally infeasible" if sol.infeasible else
                       f"IPOPT ended {sol.status} from two starts, no candidate feasible")
                return LoopOutcome(False, f"no design within the bounds meets the requirements "
                                   f"over {len(scen)} scenario(s) ({why})",
                                   sol.x, None, None, tuple(scen), tuple(steps), True)
            target = sol.t if loop.kind == "max_margin" else required
            worst = loop.worst(sol.x, scen[1:], target)
            steps.append(DesignStep(len(scen), sol.x.copy(),
                                    _objective(loop.kind, loop.setup, sol.x, sol.t),
                                    sol.status, sol.iterations, sol.seconds, worst.value,
                                    worst.theta.copy(), worst.seconds, sol.attempts))
            bar.update(1)
            margin = worst.value if loop.kind == "max_margin" else None
            if worst.value >= target - loop.tolerance:
                return LoopOutcome(True, "certified: the worst-case search at the design finds "
                                   "nothing below the requirement", sol.x, margin, worst,
                                   tuple(scen), tuple(steps))
            if _seen(worst.theta, scen):
                return LoopOutcome(False, "not certified: the worst case is already a scenario "
                                   f"(IPOPT: {sol.status})", sol.x, margin, worst, tuple(scen),
                                   tuple(steps))
            scen.append(worst.theta.copy())
            x = sol.x
    finally:
        bar.close()
    return LoopOutcome(False, f"not certified within design.max_scenarios = {loop.max_scenarios}",
                       x, None, worst, tuple(scen), tuple(steps))
