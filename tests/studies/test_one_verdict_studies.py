"""The worst-case family and the paper studies take their verdict from the hazard metric.

Each study's collision, verdict and min clearance are compared with the
``simulate`` command's study (:func:`~sepcasadi.studies.nominal.run_nominal`)
run independently at the same parameters, given to it through the problem
loader's ``--set`` overrides; a pair contact's class is checked against the
bodies' own clear times; the earliest contact of a worst case on the floor
against an independent re-simulation at its multipliers.
"""

from __future__ import annotations

import json
from types import SimpleNamespace

import numpy as np
import pytest

from sepcasadi.cli import main
from sepcasadi.problem.loader import load_problem
from sepcasadi.report.critical_slope import summary_entries as critical_summary
from sepcasadi.report.worst_case import console_worst_case
from sepcasadi.report.worst_case import summary_entries as worst_summary
from sepcasadi.runtime.hazard import HazardMetric
from sepcasadi.runtime.verdict import PAIR_AFTER_CLEAR
from sepcasadi.studies.critical_slope import CriticalSlopeOptions, run_critical_slope
from sepcasadi.studies.nominal import run_nominal
from sepcasadi.studies.paper import ADVERSE, NOMINAL, run_paper_study
from sepcasadi.studies.worst_case import WorstCaseOptions, run_worst_case
from sepcasadi.studies.worst_case_checks import study_status
from tests.conftest import PROBLEMS

# the paper at 1.2 deg on the estimate reading: its 25 % adverse strap-ons touch each other
# after both are clear of the core
PAPER_1P2 = PROBLEMS / "paper_1p2deg_estimate.yaml"
# A problem whose nominal case collides: the paper's configuration on the finless
# geometric estimate of the free bodies.
NOMINAL_COLLIDES = PROBLEMS / "paper_4deg_estimate.yaml"
FAILURE = ["analysis.pair_contact=failure"]


def _overrides(names: tuple[str, ...], values: np.ndarray) -> list[str]:
    return [f"{n}={float(v)!r}" for n, v in zip(names, values, strict=True)]


def _multiplier_overrides(traj) -> list[str]:
    """``--set`` items giving a run's aero multipliers (read from its parameter vector)."""
    tab = traj.model.params
    keys = [n for n in tab.names if ".aero.multipliers." in n]
    return _overrides(tuple(keys), np.array([traj.p[tab.index(k)] for k in keys]))


def _simulate(path, overrides: list[str]) -> HazardMetric:
    """The ``simulate`` study's hazard metric of the problem with ``overrides``."""
    return run_nominal(load_problem(path, overrides)).hazard


def _same_verdict(got: HazardMetric, want: HazardMetric) -> None:
    assert got.collision is want.collision
    assert got.verdict == want.verdict
    assert got.min_clearance_m == pytest.approx(want.min_clearance_m, abs=1e-9)
    for b in want.bodies:
        assert got.body(b.name).min_clearance_m == pytest.approx(b.min_clearance_m, abs=1e-9)
        assert got.body(b.name).collision is b.collision


# --- the paper_1p2deg adverse pair contact after both are clear --------------------------


@pytest.mark.parametrize("rule", [[], FAILURE], ids=["report", "failure"])
def test_pair_contact_after_clear_fails_only_where_the_problem_says(rule, tmp_path):
    study = run_paper_study(load_problem(PAPER_1P2, rule))
    hz = study.hazard[ADVERSE]
    pair = [c for c in hz.contacts if c.partner != "core"]
    assert pair, "the 25 % adverse case's strap-ons touch each other"
    c = pair[0]
    assert {c.body, c.partner} == set(study.problem.strapons)
    # both are clear of the core before they touch: the class the bodies' clear times give
    clear = [hz.body(n).t_clear_s for n in (c.body, c.partner)]
    assert all(t is not None and t < c.t_s for t in clear)
    assert c.contact_class == PAIR_AFTER_CLEAR
    assert not [x for x in hz.contacts if x.partner == "core"]
    failing = bool(rule)
    assert c.failure is failing and hz.collision is failing
    assert hz.verdict == ("collision" if failing else "clear")
    assert hz.t_first_failure_s == (c.t_s if failing else None)
    assert study.findings["adverse_collision_free"] is not failing
    # the CLI's summary says the same (the adverse case heads it)
    out = tmp_path / "h"
    sets = [x for r in rule for x in ("--set", r)]
    assert main(["heuristic", str(PAPER_1P2), "--out", str(out), "--quiet", *sets]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["collision"] is failing and s["verdict"] == hz.verdict
    assert s["min_clearance_m"] == pytest.approx(hz.min_clearance_m, abs=1e-12)
    classes = [x["class"] for x in s["contacts"] if x["partner"] != "core"]
    assert classes == [PAIR_AFTER_CLEAR]
    assert s["definitions"]["pair_contact"] == ("failure" if failing else "report")
    assert s["nominal"]["collision"] is False


# --- critical-slope and heuristic agree with simulate ------------------------------------


@pytest.mark.parametrize("path", [PAPER_1P2, NOMINAL_COLLIDES], ids=lambda p: p.stem)
def test_heuristic_verdicts_are_simulates(path):
    study = run_paper_study(load_problem(path))
    _same_verdict(study.hazard[NOMINAL], _simulate(path, []))
    _same_verdict(study.hazard[ADVERSE], _simulate(path, _multiplier_overrides(study.adverse)))


@pytest.mark.parametrize(("path", "rule"), [(PAPER_1P2, []), (PAPER_1P2, FAILURE),
                                           (NOMINAL_COLLIDES, [])],
                         ids=["paper_1p2deg", "paper_1p2deg-pair-failure", "nominal-collides"])
def test_critical_slope_verdicts_are_simulates(path, rule):
    res = run_critical_slope(load_problem(path, rule),
                             CriticalSlopeOptions(n_sweep=2, tolerance=100.0))
    for case in ("nominal", "adverse"):
        sets = [] if case == "nominal" else _multiplier_overrides(res.default_runs[case])
        want = _simulate(path, rule + sets)
        _same_verdict(res.default_hazard[case], want)
        assert res.default_metric[case] == pytest.approx(want.min_clearance_m, abs=1e-9)
    if rule:  # the pair contact after clear fails here, though the core clearance is positive
        assert res.default_hazard["adverse"].collision
        assert res.default_hazard["adverse"].min_clearance_m > 0.1
    s = critical_summary(res)
    nominal = _simulate(path, rule)
    assert s["collision"] is nominal.collision and s["verdict"] == nominal.verdict
    assert s["min_clearance_m"] == pytest.approx(nominal.min_clearance_m, abs=1e-9)
    assert s["by_case"]["adverse"]["collision"] is res.default_hazard["adverse"].collision


# --- a worst case whose nominal collides: status, earliest contact, margin none ----------


@pytest.fixture(scope="module")
def colliding():
    problem = load_problem(NOMINAL_COLLIDES)
    opts = WorstCaseOptions(corners=False, n_samples=8, n_lhs_starts=0, n_screen_starts=1)
    return run_worst_case(problem, opts)


def test_worst_case_on_a_colliding_nominal_is_an_answer(colliding):
    r = colliding
    s = worst_summary(r)
    assert _simulate(NOMINAL_COLLIDES, []).collision  # the premise
    assert s["status"] in ("nominal_collides", "floor")
    assert s["status"] == "nominal_collides"  # its nominal collides, whatever the floor
    # the headline is the verified worst point's verdict, as simulate gives it there
    names = r.box.names
    worst = _simulate(NOMINAL_COLLIDES, _overrides(names, r.theta_worst))
    assert s["collision"] is worst.collision is True
    assert s["verdict"] == worst.verdict
    assert s["min_clearance_m"] == pytest.approx(worst.min_clearance_m, abs=1e-6)
    # the margin is none, with its reason
    assert r.margin is None or r.margin.margin is None
    assert "none" in r.margin_note and "collides" in r.margin_note
    lines = console_worst_case(r)
    assert lines[0].startswith("worst case ") and "COLLISION" in lines[0]
    assert any(ln.startswith("status: nominal_collides") for ln in lines)
    assert any("robustness margin: none" in ln for ln in lines)


def test_earliest_contact_over_the_box_is_verified(colliding):
    r = colliding
    s = worst_summary(r)
    e = s["earliest_contact"]
    t = s["earliest_contact_s"]
    assert e["verified"] and t is not None and t == e["earliest_contact_s"]
    # an independent run at its multipliers: its first failure is at that time
    names = tuple(e["multipliers"])
    at = _simulate(NOMINAL_COLLIDES, _overrides(names, np.array(list(e["multipliers"].values()))))
    assert at.collision and at.t_first_failure_s == pytest.approx(t, abs=1e-6)
    assert abs(e["search_t_s"] - t) <= e["tolerance_s"] <= 0.0051  # one 5 ms output interval
    assert e["contact"]["failure"] and e["contact"]["t_s"] == pytest.approx(t, abs=1e-9)
    # the box holds the nominal, heuristic and worst points: none touches earlier
    for case in ("nominal", "heuristic", "worst"):
        assert r.hazard[case].t_first_failure_s >= t - 1e-6, case
    assert t < r.hazard["nominal"].t_first_failure_s - 0.05  # the box makes it earlier
    assert any("earliest first contact over the box" in ln and f"{t:.4f} s" in ln
               for ln in console_worst_case(r))


def test_status_floor_and_nominal_collides_are_answers_not_solver_failures():
    """The status from the nominal's verdict and the box minimum against the floor; an
    IPOPT status that is not a success does not make it a failure."""
    def search(value, converged):
        best = SimpleNamespace(value=value, status="Maximum_Iterations_Exceeded")
        return SimpleNamespace(best=best, n_at_best=int(converged))

    clear = SimpleNamespace(collision=False, reason="")
    hit = SimpleNamespace(collision=True, reason="windward hits the core at 0.830 s")
    assert study_status(clear, search(-0.9995, False), -1.0, 1e-3)[0] == "floor"
    assert study_status(clear, search(-0.99, False), -1.0, 1e-3)[0] == "unconverged"
    assert study_status(clear, search(0.18, True), -1.0, 1e-3) == ("converged", "")
    status, why = study_status(hit, search(-1.0, False), -1.0, 1e-3)
    assert status == "nominal_collides" and "0.830 s" in why
