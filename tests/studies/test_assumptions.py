"""The assumption ledger: each alternative is the problem file edited by hand.

The hand-edited problems are loaded through ``--set`` overrides (the loader's
path, not the ledger's ``with_entries``), built and run here; the ledger's
hazard metric must equal theirs. On the estimate reading the alternatives
move the nominal minimum clearance (it collides at 0.83 s, after the aero
loads have acted), so a ledger that ignored its edit would fail.
"""

from __future__ import annotations

import pytest

from sepcasadi.model.build import build_model
from sepcasadi.problem.loader import load_problem
from sepcasadi.runtime.hazard import hazard_metric
from sepcasadi.runtime.simulate import simulate
from sepcasadi.studies.assumptions import join_variant, nozzle_variant, run_ledger
from tests.conftest import PROBLEMS

ESTIMATE = PROBLEMS / "paper_4deg_estimate.yaml"
VM = ["simulation.compiled=false"]
ADVERSE = {"strapons.windward.aero.multipliers.C_YMF": 1.25,
           "strapons.windward.aero.multipliers.C_SF": 1.25}
BOTH = ("leeward", "windward")


def _hazard(problem):
    model = build_model(problem)
    p = model.params.nominal()
    out = {}
    for case in ("nominal", "adverse"):
        q = p if case == "nominal" else model.params.with_values(p, ADVERSE)
        out[case] = hazard_metric(simulate(model, q, problem.simulation))
    return model, out


@pytest.fixture(scope="module")
def ledger():
    problem = load_problem(ESTIMATE, VM)
    model, file_hazard = _hazard(problem)
    return run_ledger(problem, model, ADVERSE, file_hazard), file_hazard


@pytest.mark.slow  # ~18 s: the ledger (3 builds, 6 runs) and 3 hand-edited problems
@pytest.mark.parametrize(("entry", "overrides"), [
    ("rate damping", [f"strapons.{s}.aero.damping.C_mq=0" for s in BOTH]),
    ("dynamic pressure", ["environment.dynamic_pressure_model=constant"]),
    ("nozzle geometry", ["core.surface.aft_length=0", "core.surface.aft_radius=null",
                         *(f"strapons.{s}.surface.aft_length=0" for s in BOTH),
                         *(f"strapons.{s}.surface.aft_radius=null" for s in BOTH)]),
])
def test_ledger_alternative_is_the_hand_edited_problem(ledger, entry, overrides):
    table, file_hazard = ledger
    row = next(e for e in table.entries if e.name == entry)
    _, hand = _hazard(load_problem(ESTIMATE, VM + overrides))
    moved = False
    for case in ("nominal", "adverse"):
        for s in BOTH:
            alt, ref = row.alternative.cases[case][s], hand[case].body(s)
            assert alt.min_clearance_m == pytest.approx(ref.min_clearance_m, abs=1e-9)
            assert alt.collision == ref.collision
            assert row.file.cases[case][s].min_clearance_m == \
                file_hazard[case].body(s).min_clearance_m
            moved |= abs(alt.min_clearance_m - row.file.cases[case][s].min_clearance_m) > 1e-3
    assert moved  # the assumption matters on this problem: the comparison can fail


def test_join_entry_follows_the_form():
    """The join applies to the inferred reading only; its alternative is the
    other end of the linear fit (test data's edge against the paper's 12 deg)."""
    paper = load_problem(PROBLEMS / "paper_4deg.yaml")
    two = load_problem(PROBLEMS / "verification" / "two_column.yaml")
    key = "strapons.windward.aero.free_body.two_column_fit.fitted_range_deg"
    assert join_variant(paper)[1].entries[key] is None
    assert join_variant(two)[1].entries[key] == [-12.0, 12.0]
    assert join_variant(load_problem(ESTIMATE))[1] is None


def test_nozzle_entry_edits_every_framed_body():
    variant = nozzle_variant(load_problem(ESTIMATE))[1]
    assert {k for k, v in variant.entries.items() if k.endswith("aft_length")} == {
        "core.surface.aft_length", "strapons.leeward.surface.aft_length",
        "strapons.windward.surface.aft_length"}
