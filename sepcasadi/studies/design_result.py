"""The design study's options and its frozen result (numbers and trajectories)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from sepcasadi.runtime.hazard import HazardMetric
from sepcasadi.runtime.settings import IntegratorSettings
from sepcasadi.runtime.simulate import Trajectory
from sepcasadi.studies.design_tipoff import StraponTipoff
from sepcasadi.studies.design_worst import WorstOptions


@dataclass(frozen=True)
class DesignOptions:
    """Settings of the design study (defaults: the command line's)."""

    search: IntegratorSettings = field(default_factory=IntegratorSettings.search)
    worst: WorstOptions = field(default_factory=WorstOptions)
    compiled: bool | None = None  # compiled C evaluator; None: simulation.compiled
    tolerance: float = 1e-4  # [m] the certificate: worst >= required - tolerance
    max_polish: int = 3  # re-solves raising the NLP's requirement by the verified shortfall
    trade: bool = False  # the trade curve (design.trade_margins_m; --trade-curve)
    paper: bool = True  # assess the problem file's own springs
    ipopt: dict | None = None  # merged over the design NLP's IPOPT settings


@dataclass(frozen=True)
class DesignStep:
    """One round of scenario iteration: the design NLP, then the worst case at its design."""

    n_scenarios: int
    x: np.ndarray
    objective_value: float  # energy [J], peak force [N] or margin [m]
    nlp_status: str
    nlp_iterations: int
    nlp_seconds: float
    worst_value: float  # [m] the worst case found at x (grid metric, search settings)
    worst_theta: np.ndarray
    worst_seconds: float
    nlp_attempts: tuple[str, ...] = ()  # each IPOPT run of the round (nlp_seconds: all)


@dataclass(frozen=True)
class Assessment:
    """A design re-simulated at tight tolerance, nominal and at its worst case."""

    x: np.ndarray
    energy: float  # [J] total stored spring energy
    peak_force: float  # [N] largest spring force
    nominal: Trajectory
    worst: Trajectory
    nominal_hazard: HazardMetric  # reported (refined) values
    worst_hazard: HazardMetric
    worst_theta: np.ndarray
    worst_search_value: float | None  # [m] grid metric at the worst case (None: no box)
    nominal_tipoff: tuple[StraponTipoff, ...] = ()  # at each strap-on's release
    worst_tipoff: tuple[StraponTipoff, ...] = ()

    @property
    def max_tipoff_rate(self) -> float:
        """[rad/s] the largest |tip-off rate|, nominal and worst case."""
        return max((abs(b.rate_rad_s) for b in (*self.nominal_tipoff, *self.worst_tipoff)),
                   default=0.0)


@dataclass(frozen=True)
class TradePoint:
    """One point of the trade curve: least energy at a required margin."""

    required_margin_m: float
    feasible: bool
    x: np.ndarray | None
    energy: float | None  # [J]
    nominal_min_clearance_m: float | None
    worst_min_clearance_m: float | None
    n_scenarios: int
    note: str = ""
    optimal: bool = False  # the last design NLP converged (else feasible, not shown optimal)
    max_tipoff_rate_deg_s: float | None = None  # verified, nominal and worst case


@dataclass(frozen=True)
class DesignResult:
    """Everything the design study found (see :mod:`sepcasadi.studies.design`).

    ``feasible`` False: no design within the bounds meets the requirements
    (or the scenario iteration did not certify one); ``x`` is then the best
    achievable design, ``best_margin_m`` its margin, and ``reason`` says why.
    """

    problem_name: str
    objective: str
    variables: tuple[str, ...]
    lower: np.ndarray
    upper: np.ndarray
    feasible: bool
    reason: str
    required_margin_m: float
    x: np.ndarray
    assignment: Mapping[str, float]  # problem-file path -> value (``--set``)
    best_margin_m: float | None  # max-margin / infeasible: the margin reached [m]
    design: Assessment
    paper: Assessment | None
    paper_assignment: Mapping[str, float] | None
    box_names: tuple[str, ...]
    scenarios: tuple[np.ndarray, ...]
    steps: tuple[DesignStep, ...]
    trade: tuple[TradePoint, ...]
    robust: bool
    search_settings: IntegratorSettings
    verify_settings: IntegratorSettings
    solver: Mapping[str, object]
    timings_s: Mapping[str, float]
    warnings: tuple[str, ...] = ()
    requirements: Mapping[str, float | None] = field(default_factory=dict)  # as given
    trade_computed: bool = False  # the trade curve was asked for and solved
