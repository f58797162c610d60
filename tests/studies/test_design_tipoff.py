"""The design's tip-off-rate requirement and spring stations as design variables.

Tip-off (problems/verification/design_tipoff.yaml): one spring at the
strap-on's CG and 1 m forward of the core's turns only the core; a short
push gives the impulse closed form (test_physics_springs.py's offset case):
``J = delta sqrt(k mu_eff)``, ``1/mu_eff = 1/m_C + 1/m_S + 1/I_C`` (lever 1 m),
tip-off rate ``J / I_C``, linear in the compression ``delta``. Stations
(design_station.yaml): the least-energy stiffness and station, against a
dense scan of re-simulations (for each station, the least stiffness that
meets the requirement, by root finding on the re-simulated hazard metric).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq

from sepcasadi.cli import main
from sepcasadi.model.build import build_model
from sepcasadi.problem.loader import load_problem
from sepcasadi.report.design import summary_entries
from sepcasadi.runtime.hazard import hazard_metric
from sepcasadi.runtime.simulate import make_simulator
from sepcasadi.studies.design import _box, run_design
from sepcasadi.studies.design_setup import build_design
from sepcasadi.studies.design_tipoff import TipoffCheck

VER = Path(__file__).resolve().parents[2] / "problems" / "verification"
K, I_CORE, BUDGET = 1.0e6, 40000.0, 2000.0  # design_tipoff.yaml
MU_EFF = 1.0 / (1 / 8000.0 + 1 / 2000.0 + 1.0 / I_CORE)
LIMIT = math.radians(2.0)
REQUIRED_AT_T = 0.30  # design_station.yaml
SPRING = "strapons.booster.springs.0"


def _rate_closed_form(delta: float) -> float:
    return delta * math.sqrt(K * MU_EFF) / I_CORE


@pytest.fixture(scope="module")
def tipoff():
    return run_design(load_problem(VER / "design_tipoff.yaml"))


def test_tipoff_rate_matches_the_impulse_closed_form():
    """Re-simulated (exact) and sampled (the NLP's) rates against J / I_C."""
    delta = math.sqrt(2 * BUDGET / K)
    problem = load_problem(VER / "design_tipoff.yaml", [f"{SPRING}.compression={delta}"])
    model = build_model(problem)
    traj = make_simulator(model, problem.simulation)(model.params.nominal())
    (got,) = TipoffCheck(model).at_release(traj, hazard_metric(traj))
    assert got.rate_rad_s == pytest.approx(_rate_closed_form(delta), rel=5e-3)
    assert got.relative_rate_norm_rad_s == pytest.approx(abs(got.rate_rad_s), rel=1e-9)
    setup = build_design(problem, model, _box(problem, model))
    sampled = float(np.array(setup.functions.clearance([delta], np.zeros((0, 1)))[2]).ravel()[0])
    assert sampled == pytest.approx(got.rate_rad_s, abs=math.radians(1e-3))


def test_active_tipoff_limit_is_met_on_re_simulation(tipoff):
    """The budget alone allows 63 mm (3.6 deg/s); the 2 deg/s limit binds first."""
    assert tipoff.feasible
    rates = [b.rate_rad_s for b in (*tipoff.design.nominal_tipoff, *tipoff.design.worst_tipoff)]
    assert max(abs(r) for r in rates) <= LIMIT * (1 + 1e-3)
    assert max(abs(r) for r in rates) >= LIMIT * (1 - 2e-3)  # active
    delta = tipoff.x[0]
    assert delta < math.sqrt(2 * BUDGET / K) - 0.01
    assert delta == pytest.approx(LIMIT / _rate_closed_form(1.0), rel=5e-3)
    entries = summary_entries(tipoff)
    assert entries["requirements"]["max_tipoff_rate_deg_s"] == 2.0
    assert entries["max_tipoff_rate_deg_s"] == pytest.approx(2.0, abs=3e-3)
    assert entries["final_worst_case"]["tipoff"]["nominal"][0]["tipoff_rate_deg_s"] > 0


def test_unmeetable_tipoff_limit_is_reported_infeasible(tmp_path):
    """A 15 cm margin needs delta >= ~5 cm, whose tip-off exceeds 2 deg/s: exit 1."""
    out = tmp_path / "out"
    sets = ["design.objective=energy", "design.budget=null",
            "design.requirements.min_clearance_m=0.15"]
    args = ["design", str(VER / "design_tipoff.yaml"), "--out", str(out), "--quiet"]
    assert main([*args, *[a for s in sets for a in ("--set", s)]]) == 1
    summary = json.loads((out / "summary.json").read_text())
    assert summary["feasible"] is False
    assert summary["best_margin_m"] < 0.15
    assert summary["max_tipoff_rate_deg_s"] <= 2.0 * (1 + 1e-3)


def _scan_least_energy(stations: np.ndarray) -> np.ndarray:
    """For each station, the least energy meeting c(T) >= 0.30 m (re-simulations)."""
    problem = load_problem(VER / "design_station.yaml")
    model = build_model(problem)
    sim = make_simulator(model, problem.simulation)
    names = model.params.names
    i_k = names.index(f"{SPRING}.stiffness")
    i_s, i_c = (names.index(f"{SPRING}.{n}[0]") for n in ("strapon_point_S", "core_point_C"))
    p0 = model.params.nominal()
    delta = float(p0[names.index(f"{SPRING}.compression")])

    def shortfall(k: float, s: float) -> float:
        p = p0.copy()
        p[i_k], p[i_s], p[i_c] = k, p0[i_s] + s, p0[i_c] + s
        return hazard_metric(sim(p)).bodies[0].clearance_at_clear_m - REQUIRED_AT_T

    return np.array([0.5 * brentq(shortfall, 1e5, 2e6, args=(s,), xtol=0.1) * delta**2
                     for s in stations])


@pytest.mark.slow
def test_station_design_matches_a_dense_scan():
    r = run_design(load_problem(VER / "design_station.yaml"))
    assert r.feasible and r.steps[-1].nlp_status == "Solve_Succeeded"
    h = r.design.nominal_hazard
    assert h.bodies[0].clearance_at_clear_m >= REQUIRED_AT_T - 1e-4
    s_design = r.x[1]
    assert r.assignment[f"{SPRING}.core_point_C.0"] == pytest.approx(1.0 + s_design)
    coarse = np.linspace(-0.3, 0.4, 15)
    e_coarse = _scan_least_energy(coarse)
    j = int(np.argmin(e_coarse))
    assert 0 < j < len(coarse) - 1  # an interior optimum: the station matters
    assert e_coarse[0] > 1.005 * e_coarse[j]
    fine = np.linspace(coarse[j] - 0.05, coarse[j] + 0.05, 11)
    e_fine = _scan_least_energy(fine)
    a, b, c = np.polyfit(fine, e_fine, 2)
    s_scan, e_scan = -b / (2 * a), c - b**2 / (4 * a)
    assert s_design == pytest.approx(s_scan, abs=0.01)
    assert r.design.energy == pytest.approx(e_scan, rel=2e-4)
