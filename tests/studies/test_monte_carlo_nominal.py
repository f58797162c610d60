"""A one-sample Monte Carlo at the nominal gives the accurate path's one verdict.

On ``paper_4deg_estimate.yaml`` (the estimate reading) the nominal windward
strap-on hits the core at 0.83 s and the leeward one touches the windward one
at 1.27 s after both are clear
(hazard_metric on ``simulate``, the reference here). Every sample of the run
is drawn at the nominal (the dispersion plan patched), so the whole study
(evaluation, verdict, statistics) runs on a case with a known answer.
"""

from __future__ import annotations

import numpy as np
import pytest

from sepcasadi.model.build import build_model
from sepcasadi.problem.loader import load_problem
from sepcasadi.runtime.compiler import find_compiler
from sepcasadi.runtime.hazard import hazard_metric
from sepcasadi.runtime.simulate import simulate
from sepcasadi.studies.dispersion import DispersionPlan
from sepcasadi.studies.monte_carlo import MonteCarloOptions, run_monte_carlo
from sepcasadi.studies.monte_carlo_batch import BATCH_SETTINGS
from sepcasadi.studies.monte_carlo_check import TOLERANCE_M, reference_simulation
from tests.conftest import PROBLEMS

PAPER = PROBLEMS / "paper_4deg_estimate.yaml"


def _at_nominal(monkeypatch: pytest.MonkeyPatch, model) -> None:
    nominal = model.params.nominal()

    def samples(self, seed, start, stop):
        return np.tile(nominal[list(self.indices)], (stop - start, 1))

    monkeypatch.setattr(DispersionPlan, "samples", samples)


@pytest.fixture(scope="module")
def problem():
    return load_problem(PAPER)


@pytest.fixture(scope="module")
def model(problem):
    return build_model(problem)


def _run(problem, model, backend: str):
    with pytest.MonkeyPatch.context() as mp:
        _at_nominal(mp, model)
        return run_monte_carlo(problem, MonteCarloOptions(n=1, backend=backend, check=0,
                                                          importance=0))


def _assert_same_verdict(res, ref, tol: float) -> None:
    v = res.verdict
    assert bool(v.collision.any()) == ref.collision
    assert v.verdict[0] == ref.verdict
    for j, b in enumerate(ref.bodies):
        assert bool(v.collision[0, j]) == b.collision, b.name
        assert v.strapon_verdict[0, j] == b.verdict, b.name
        assert abs(res.clearance_by_strapon[0, j] - b.min_clearance_m) <= tol, b.name
    classes = {(c.body, c.partner): c.contact_class for c in ref.contacts}
    pair = {(res.strapons[a], res.strapons[b]): v.pair_class[0, k]
            for k, (a, b) in enumerate(res.pairs)}
    assert pair == {k: c for k, c in classes.items() if k[1] != "core"}
    core = {res.strapons[j] for j in range(len(res.strapons))
            if np.isfinite(res.t_core_contact_by_strapon[0, j])}
    assert core == {k[0] for k in classes if k[1] == "core"}


def test_the_reference_case_is_what_the_module_says(problem, model):
    ref = hazard_metric(simulate(model, model.params.nominal(), problem.simulation))
    got = {(c.body, c.partner, c.contact_class) for c in ref.contacts}
    assert got == {("windward", "core", "core"), ("leeward", "windward", "pair_after_clear")}
    assert ref.collision and not ref.body("leeward").collision


def test_vm_backend_gives_the_accurate_verdict_to_1e_9_m(problem, model):
    """Against simulate with the batch path's own settings on the VM (the same
    integration), the study adds nothing: 1e-9 m."""
    res = _run(problem, model, "vm")
    sim = problem.simulation.model_copy(update={"compiled": False})
    ref = hazard_metric(simulate(model, model.params.nominal(), sim, settings=BATCH_SETTINGS))
    _assert_same_verdict(res, ref, 1e-9)
    assert res.verdict.failure_class[0] == "core"
    assert res.stats.failures_by_class["core"].count == 1
    assert res.stats.pair_after_clear == 1
    assert res.stats.failures_by_class_by_strapon["leeward"]["pair_after_clear"] == 0


@pytest.mark.skipif(find_compiler() is None, reason="no C compiler")
def test_rk4_backend_gives_the_accurate_verdict_within_its_tolerance(problem, model):
    """Against the accuracy check's reference (problem settings, 5x finer output
    grid): the rk4 backend's stated tolerance, TOLERANCE_M."""
    res = _run(problem, model, "rk4")
    assert res.backend == "rk4"
    sim = reference_simulation(problem.simulation)
    ref = hazard_metric(simulate(model, model.params.nominal(), sim))
    _assert_same_verdict(res, ref, TOLERANCE_M)
    assert res.stats.pair_after_clear == 1 and res.stats.collisions == 1


def test_pair_after_clear_fails_only_under_the_failure_rule(problem, model):
    strict = problem.model_copy(update={"analysis": problem.analysis.model_copy(
        update={"pair_contact": "failure"})})
    default, failing = _run(problem, model, "vm"), _run(strict, build_model(strict), "vm")
    lee = default.strapons.index("leeward")
    assert not default.verdict.collision[0, lee]
    assert default.verdict.strapon_class[0, lee] == "none"
    assert failing.verdict.collision[0, lee]
    assert failing.verdict.strapon_class[0, lee] == "pair_after_clear"
    assert failing.stats.failures_by_class_by_strapon["leeward"]["pair_after_clear"] == 1
    # the sample fails by its earliest failure contact: windward's core contact at 0.83 s
    assert failing.verdict.failure_class[0] == default.verdict.failure_class[0] == "core"
