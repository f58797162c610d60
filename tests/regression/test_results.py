"""The committed results/ match what the code computes now.

Each committed ``results/<problem>/<study>/summary.json`` is regenerated in
a temporary folder by the same command and its headline numbers compared:
a change that moves a published figure must regenerate ``results/`` (and
say why in ``results/README.md``), not slip through. The expected values
are the committed files, not numbers typed here.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from sepcasadi.cli import main

ROOT = Path(__file__).resolve().parents[2]
#: the paper's two readings of its unprinted free-body figures, each with its results
READINGS = ("paper_4deg", "paper_4deg_estimate")
TOL_M = 1e-6  # [m] integrator tolerances are 1e-10; the refinement of the hazard metric 1e-9


def _committed(reading: str, study: str) -> dict:
    path = ROOT / "results" / reading / study / "summary.json"
    if not path.exists():
        pytest.skip(f"{path} is not committed")
    return json.loads(path.read_text())


def _rerun(tmp_path: Path, reading: str, command: str, committed: dict) -> dict:
    out = tmp_path / command
    overrides = [f"{k}={json.dumps(v)}" for k, v in committed.get("overrides", {}).items()]
    argv = [command, str(ROOT / "problems" / f"{reading}.yaml"), "--out", str(out), "--quiet"]
    for item in overrides:
        argv += ["--set", item]
    assert main(argv) == 0
    return json.loads((out / "summary.json").read_text())


def _same_headline(new: dict, old: dict) -> None:
    assert new["collision"] == old["collision"]
    assert new.get("verdict") == old.get("verdict")
    assert new["min_clearance_m"] == pytest.approx(old["min_clearance_m"], abs=TOL_M)
    for name, body in old.get("bodies", {}).items():
        for key in ("min_clearance_m", "t_min_clearance_s", "t_first_contact_s"):
            if body.get(key) is None:
                assert new["bodies"][name].get(key) is None
            else:
                assert new["bodies"][name][key] == pytest.approx(body[key], abs=TOL_M), key


@pytest.mark.parametrize("reading", READINGS)
@pytest.mark.parametrize(("command", "study"), [("simulate", "simulate"),
                                                ("heuristic", "paper_studies")])
def test_study_reproduces_its_committed_summary(tmp_path, reading, command, study):
    old = _committed(reading, study)
    new = _rerun(tmp_path, reading, command, old)
    _same_headline(new, old)
    if command == "heuristic":
        _same_headline(new["nominal"], old["nominal"])
        assert new["findings"] == old["findings"]


@pytest.mark.parametrize("reading", READINGS)
def test_critical_slopes_reproduce(tmp_path, reading):
    old = _committed(reading, "critical_slope")
    new = _rerun(tmp_path, reading, "critical-slope", old)
    for key in ("critical_yawing_moment_slope_per_rad", "critical_side_force_slope_per_rad"):
        assert new[key] == pytest.approx(old[key], abs=0.05)  # bisection tolerance 0.02/rad


@pytest.mark.slow
@pytest.mark.parametrize("reading", READINGS)
def test_worst_case_reproduces(tmp_path, reading):
    old = _committed(reading, "worst_case")
    new = _rerun(tmp_path, reading, "worst-case", old)
    assert new["collision"] == old["collision"]
    assert new["min_clearance_m"] == pytest.approx(old["min_clearance_m"], abs=1e-4)
