"""The worst-case study's options and its frozen result (numbers and trajectories)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from sepcasadi import names
from sepcasadi.runtime.hazard import HazardMetric
from sepcasadi.runtime.metrics import Metric, MetricValue
from sepcasadi.runtime.settings import IntegratorSettings
from sepcasadi.runtime.simulate import Trajectory
from sepcasadi.solvers.box import UncertainBox
from sepcasadi.solvers.continuation import ContinuationMargin
from sepcasadi.solvers.margin import MarginStep
from sepcasadi.solvers.multistart import SearchResult
from sepcasadi.studies.worst_case_contact import EarliestContact

#: statuses of the study: the box minimum found by a converged NLP; found by a start that
#: did not converge; the nominal case collides already; the box minimum is the floor
STATUSES = ("converged", "unconverged", "nominal_collides", "floor")


@dataclass(frozen=True)
class WorstCaseOptions:
    """Settings of the worst-case study (defaults: the command line's)."""

    strapon: str | None = None  # metric of one strap-on (default: all)
    objective: str = "min_clearance_m"  # or "clearance_at_clear_m", or "window"
    n_samples: int = 512  # Latin-hypercube check points
    n_lhs_starts: int = 2  # NLP starts from a further space-filling sample
    n_screen_starts: int = 2  # NLP starts at linearised worst corners of entries
    seed: int = 0
    corners: bool = True
    margin: bool = True
    s_max: float = 3.0
    margin_tolerance: float = 0.02
    allow_sign_change: bool = True
    search: IntegratorSettings = field(default_factory=IntegratorSettings.search)
    threads: int = 2
    compiled: bool | str | None = None  # True/False/"auto"; None: simulation.compiled
    ipopt: dict[str, Any] | None = None
    verify_tolerance: float = 1e-4  # [m] allowed |search - accurate| at the optimum
    compare_tolerance: float = 1e-6  # [m] NLP vs checks, both at search settings


@dataclass(frozen=True)
class Sensitivity:
    """Derivative of the metric at a point, through its active entry (tight tolerance)."""

    theta: np.ndarray
    value: float  # the active entry at theta [m], by the gradient's integrator
    active: MetricValue  # where the metric is attained (on the accurate trajectory)
    strapon: str  # whose clearance that is
    gradient: np.ndarray  # d metric / d theta [m per unit of each parameter]


@dataclass(frozen=True)
class PointCheck:
    """Best of a set of points of the box (corners or a sample), at search settings."""

    value: float | None  # None: not evaluated
    theta: np.ndarray | None
    n: int
    exhaustive: bool = False  # corners: every corner of the box
    varied: tuple[str, ...] = ()  # corners: the entries varied (others nominal)
    seed: int | None = None  # samples: the seed


@dataclass(frozen=True)
class MarginEnd:
    """One end of the margin bracket, re-simulated at tight tolerance."""

    key: str  # "at_margin" or "at_collision"
    step: MarginStep
    trajectory: Trajectory | None  # None: the re-simulation failed (see note)
    note: str = ""
    hazard: HazardMetric | None = None  # the hazard metric of ``trajectory``


@dataclass(frozen=True)
class WorstCaseResult:
    """Everything the worst-case study found (see :mod:`sepcasadi.studies.worst_case`).

    Values are the metric (:attr:`metric`: the grid form of the hazard
    metric ``objective`` of :attr:`strapons`, or the window minimum) in
    metres; :attr:`hazard` holds the reported hazard metric (refined between
    samples, times and parts) of the ``nominal``, ``heuristic`` and ``worst``
    cases, :attr:`validity` the aero model's validity along them (and the
    margin's ends); trajectories are accurate re-simulations (the report
    reads them, it never simulates). :attr:`status` says what the box
    minimum is (:data:`STATUSES`); on ``nominal_collides`` and ``floor``
    :attr:`earliest_contact` holds the second objective, the earliest first
    contact over the box (:mod:`sepcasadi.studies.worst_case_contact`).
    """

    problem_name: str
    fraction: float  # the box's aero fraction (labels)
    box: UncertainBox
    metric: Metric
    strapons: tuple[str, ...]  # strap-on of each metric output
    nominal: Trajectory
    heuristic: Trajectory
    worst: Trajectory
    theta_heuristic: np.ndarray
    search: SearchResult
    entry_labels: tuple[str, ...]  # label of each NLP entry (output at time)
    verified: MetricValue  # the metric on the accurate re-simulation of the worst case
    nominal_value: MetricValue
    heuristic_value: MetricValue
    corners: PointCheck
    samples: PointCheck
    sensitivity_nominal: Sensitivity
    sensitivity_worst: Sensitivity
    margin: ContinuationMargin | None
    margin_ends: tuple[MarginEnd, ...]
    search_settings: IntegratorSettings
    verify_settings: IntegratorSettings
    timings_s: Mapping[str, float]
    warnings: tuple[str, ...]
    objective: str = "min_clearance_m"
    hazard: Mapping[str, HazardMetric] = field(default_factory=dict)
    validity: Mapping[str, dict] = field(default_factory=dict)
    status: str = "converged"  # one of STATUSES
    status_reason: str = ""
    earliest_contact: EarliestContact | None = None  # on the floor or nominal collision
    margin_note: str = ""  # why the margin is none or not computed

    @property
    def worst_value(self) -> float:
        """The NLP's worst case at search settings [m]."""
        return self.search.best.value

    @property
    def theta_worst(self) -> np.ndarray:
        """Parameters of the worst case."""
        return self.search.best.theta

    def strapon_of(self, value: MetricValue) -> str:
        """The strap-on whose clearance is ``value``'s active output."""
        return names.parse(value.output).body
