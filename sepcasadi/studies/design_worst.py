"""The worst case of the uncertainty box at a fixed design, on the hazard metric.

The design study needs the worst case of the same metric its NLP
constrains: the hazard metric's grid form over every strap-on
(:func:`sepcasadi.studies.design_setup.worst_case_family`). The search is
the worst-case study's machinery (:mod:`sepcasadi.solvers`: the entry
NLP, active-entry multistart) from: the scenarios found so far, the best
of a Latin-hypercube sample, optionally the linearised worst corners of
the most promising entries and, when the box has at most 2^12 corners,
the best corner (every corner is evaluated: the aero worst cases of the
paper problem lie on corners; with corners, the nominal point is not a
start). Every value is the metric at a point of the
box, whether IPOPT converged there or not, so the lowest is a point the
design must withstand.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from sepcasadi.errors import NumericalFailure
from sepcasadi.runtime.progress import SILENT
from sepcasadi.solvers.box import MAX_CORNER_DIMENSION
from sepcasadi.solvers.formulation import build_worst_case_nlp
from sepcasadi.solvers.multistart import Start, multistart, screen_starts
from sepcasadi.studies.design_setup import DesignSetup, worst_case_family
from sepcasadi.studies.worst_case import best_of

FAILED = -1.0e3  # [m] value given to a box point where the integrator fails


@dataclass(frozen=True)
class WorstOptions:
    """Settings of the worst-case search at a design."""

    n_samples: int = 64
    seed: int = 0
    # Linearised worst corners as further starts (0: none). On the paper problem
    # (measured, 5 searches) the worst case always came from the best corner or an
    # earlier scenario, and the nominal and linearised starts cost 2/3 of the search.
    n_screen_starts: int = 0
    corners: bool = True  # evaluate every corner when there are at most 2^12
    threads: int = 2
    # From the best corner IPOPT mostly confirms the corner (bounds active): 20
    # iterations; a start it stops short is still a point of the box (its value counts).
    ipopt: dict = field(default_factory=lambda: {"ipopt.max_iter": 20})


@dataclass(frozen=True)
class WorstAtDesign:
    """The worst case found at one design."""

    value: float  # [m] the grid hazard metric there (search settings)
    theta: np.ndarray  # the box point
    n_starts: int
    n_points: int  # box points evaluated besides the NLP (samples + corners)
    best_corner: float | None  # [m] best corner's value (None: not evaluated)
    seconds: float


def worst_at(setup: DesignSetup, x: np.ndarray, known: Sequence[np.ndarray] = (),
             options: WorstOptions | None = None, target: float | None = None) -> WorstAtDesign:
    """The worst case at design ``x`` (module docstring); ``known``: earlier scenarios.

    With a ``clearance_at_clear_m`` requirement and a ``target`` margin, the
    clearance when clear enters shifted by ``target - clearance_at_clear_m``
    (:func:`~sepcasadi.studies.design_setup.worst_case_family`): the value
    found is then below ``target`` exactly when some requirement fails; so
    with a tip-off limit and a ``target``.
    """
    opts = options or WorstOptions()
    tic = time.perf_counter()
    box = setup.box
    r_clear = setup.design.requirements.clearance_at_clear_m
    shift = None if r_clear is None or target is None else target - r_clear
    family = worst_case_family(setup, x, shift, target, screen=opts.n_screen_starts > 0)
    nominal = box.clip(box.nominal)
    starts = [Start(box.clip(w), f"scenario {i}") for i, w in enumerate(known)]
    n_points, best_corner = 0, None
    if opts.n_samples:
        pts = box.latin_hypercube(opts.n_samples, opts.seed)
        v, th = best_of(family, pts, opts.threads, SILENT, "samples", FAILED)
        starts.append(Start(th, "best sample"))
        n_points += len(pts)
    if opts.corners and int(box.varying.sum()) <= MAX_CORNER_DIMENSION:
        pts = box.corners()
        best_corner, th = best_of(family, pts, opts.threads, SILENT, "corners", FAILED)
        starts.append(Start(th, "best corner"))
        n_points += len(pts)
    else:
        starts.append(Start(nominal, "nominal"))
    if opts.n_screen_starts:
        try:
            starts += screen_starts(family, box, nominal, opts.n_screen_starts)
        except RuntimeError as exc:
            raise NumericalFailure(f"design: screening the worst case failed: {exc}") from None
    nlp = build_worst_case_nlp(family.objective, box, family.q_table[0],
                               ipopt_options=opts.ipopt)
    search = multistart(nlp, family, box, starts)
    value, theta = search.best.value, search.best.theta
    # the NLP never ends above a start (1e-9: threaded and single evaluations differ)
    if best_corner is not None and best_corner < value - 1e-9:
        raise NumericalFailure("design: the worst-case search ended above its best corner")
    return WorstAtDesign(value, theta.copy(), len(search.starts), n_points, best_corner,
                         time.perf_counter() - tic)
