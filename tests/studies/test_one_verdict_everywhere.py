"""One verdict: every command and the API give the same answer for the same case.

On the paper's files (both aero readings, both incidences), ``collision``,
``verdict`` and each strap-on's ``min_clearance_m`` of ``simulate``'s study
are the reference; the heuristic's nominal case, the critical slope at the
file's own slopes, the worst case's accurate run of the nominal, ``codegen``'s
verification run, the API's ``clearance_gradient`` and a one-sample Monte
Carlo at the nominal (VM backend) must give the same, to 1e-9 m (the Monte
Carlo to its own integration settings' accuracy). Each of them
once computed its own variant (a whole-run minimum, a window minimum, any
contact a collision); a return to one of those fails here.
"""

from __future__ import annotations

import numpy as np
import pytest

import sepcasadi as sc
from sepcasadi.export_c.command import verification_summary
from sepcasadi.model.build import build_model
from sepcasadi.problem.loader import load_problem
from sepcasadi.runtime.hazard import HazardMetric
from sepcasadi.runtime.simulate import simulate
from sepcasadi.studies.critical_slope import CriticalSlopeOptions, run_critical_slope
from sepcasadi.studies.dispersion import DispersionPlan
from sepcasadi.studies.monte_carlo import MonteCarloOptions, run_monte_carlo
from sepcasadi.studies.nominal import run_nominal
from sepcasadi.studies.paper import NOMINAL, run_paper_study
from sepcasadi.studies.worst_case import WorstCaseOptions, run_worst_case
from tests.conftest import PROBLEMS

FILES = ("paper_4deg.yaml", "paper_4deg_estimate.yaml", "paper_1p2deg.yaml")
TOL = 1e-9  # [m]


@pytest.fixture(scope="module", params=FILES)
def case(request):
    problem = load_problem(PROBLEMS / request.param)
    return problem, run_nominal(problem).hazard


def _same(got: dict, want: HazardMetric) -> None:
    """``got``: collision, verdict and per-strap-on min clearance of another command."""
    assert got["collision"] is want.collision
    assert got["verdict"] == want.verdict
    for b in want.bodies:
        assert got["bodies"][b.name] == pytest.approx(b.min_clearance_m, abs=TOL), b.name


def _of(h: HazardMetric) -> dict:
    return {"collision": h.collision, "verdict": h.verdict,
            "bodies": {b.name: b.min_clearance_m for b in h.bodies}}


def test_codegen_verification_run(case):
    problem, ref = case
    model = build_model(problem)
    s = verification_summary(simulate(model, model.params.nominal(), problem.simulation))
    _same({"collision": s["collision"], "verdict": s["verdict"],
           "bodies": {k: v["min_clearance_m"] for k, v in s["bodies"].items()}}, ref)


def test_api(case):
    problem, ref = case
    model = sc.build_model(problem)
    whole = sc.clearance_gradient(problem, ["core.mass"], model=model)
    assert whole.collision is ref.collision and whole.verdict == ref.verdict
    assert whole.value == pytest.approx(ref.min_clearance_m, abs=TOL)
    for b in ref.bodies:
        one = sc.clearance_gradient(problem, ["core.mass"], strapon=b.name, model=model)
        assert one.value == pytest.approx(b.min_clearance_m, abs=TOL)
        assert one.collision is b.collision and one.verdict == b.verdict


def test_heuristic_nominal(case):
    problem, ref = case
    _same(_of(run_paper_study(problem).hazard[NOMINAL]), ref)


def test_critical_slope_at_the_files_slopes(case):
    problem, ref = case
    res = run_critical_slope(problem, CriticalSlopeOptions(n_sweep=3))
    _same(_of(res.default_hazard[NOMINAL]), ref)


@pytest.mark.slow
def test_worst_case_nominal_run(case):
    problem, ref = case
    res = run_worst_case(problem, WorstCaseOptions(n_samples=8, n_lhs_starts=0,
                                                   n_screen_starts=0, corners=False,
                                                   margin=False))
    _same(_of(res.hazard["nominal"]), ref)


def test_monte_carlo_one_sample_at_the_nominal(case):
    problem, ref = case
    model = build_model(problem)
    nominal = model.params.nominal()

    def samples(self, seed, start, stop):
        return np.tile(nominal[list(self.indices)], (stop - start, 1))

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(DispersionPlan, "samples", samples)
        res = run_monte_carlo(problem, MonteCarloOptions(n=1, backend="vm", check=0,
                                                         importance=0))
    v = res.verdict
    got = {"collision": bool(v.collision.any()), "verdict": str(v.verdict[0]),
           "bodies": {s: float(res.clearance_by_strapon[0, j])
                      for j, s in enumerate(res.strapons)}}
    # the Monte Carlo integrates with its batch settings (its own tolerances and grid;
    # studies.monte_carlo_batch.BATCH_SETTINGS): the same verdict, the clearance to that
    # integration's accuracy (2e-6 m measured on the estimate reading's deep contact)
    assert got["collision"] is ref.collision and got["verdict"] == ref.verdict
    for b in ref.bodies:
        assert got["bodies"][b.name] == pytest.approx(b.min_clearance_m, abs=1e-5), b.name
