"""Studies on strap-ons that are not the paper's windward/leeward pair.

Before, ``heuristic`` looked up ``gap_cg_windward`` (a KeyError on any other
names) and labelled the adverse case "25 %" whatever the problem's fraction.
"""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

from sepcasadi.cli import main
from tests.cli.helpers import SHORT, renamed_problem, run, summary, three_strapon_problem


def _csv(path):
    with path.open(newline="") as f:
        header = next(csv.reader(f))
    return header, np.loadtxt(path, delimiter=",", skiprows=1)


@pytest.fixture(scope="module")
def renamed(tmp_path_factory):
    folder = tmp_path_factory.mktemp("renamed")
    return renamed_problem(folder, {"windward": "alpha", "leeward": "bravo_2"})


@pytest.fixture(scope="module")
def renamed_heuristic(renamed, tmp_path_factory):
    """``heuristic`` on the renamed problem with a 10 % fraction: (status, folder)."""
    out = tmp_path_factory.mktemp("renamed_heuristic") / "out"
    code = main(["heuristic", str(renamed), "--out", str(out), "--quiet", *SHORT,
                 "--set", "uncertainty.aero_fraction=0.1"])
    return code, out


def test_heuristic_runs_on_renamed_strapons(renamed_heuristic):
    code, out = renamed_heuristic
    assert code == 0
    s = summary(out)
    assert set(s["bodies"]) == {"alpha", "bravo_2"}
    assert set(s["window_min_clearance_m"]["adverse"]) == {"alpha", "bravo_2"}
    assert s["findings"]["slowest_gap_build_up"] in {"alpha", "bravo_2"}
    assert "windward_slower_than_leeward_nominal" not in s["findings"]


def test_heuristic_writes_figs_3_to_5_and_the_table1_check(renamed_heuristic):
    """The calibration column is reproduced to rounding; the other column is
    fitted (the inferred reading of paper_4deg.yaml), and the summary says so."""
    _, out = renamed_heuristic
    s = summary(out)
    for fig in ("fig03_free_body_side_force.png", "fig04_free_body_yawing_moment.png",
                "fig05_aero_model.png"):
        assert (out / fig).stat().st_size > 0
    roles = {r["role"] for r in s["table1_check"]}
    assert roles == {"calibration", "fitted"}
    assert s["aero_reading"] == s["findings"]["aero_reading"] == "inferred (two-column)"
    assert s["findings"]["table1_check_independent"] is False
    for row in s["table1_check"]:
        if row["role"] == "calibration":
            assert abs(row["difference"]) < 5e-4
    assert s["heuristic_rule"].startswith("paper")
    assert len(s["adverse_directions"]) == len(s["heuristic_multipliers"])


def test_heuristic_uses_the_problem_fraction(renamed_heuristic):
    """Every multiplier sits at 1 +- 0.1, not at the paper's 1 +- 0.25."""
    code, out = renamed_heuristic
    s = summary(out)
    assert s["aero_fraction"] == pytest.approx(0.1)
    values = [m["value"] for m in s["heuristic_multipliers"].values()]
    assert values and all(v == pytest.approx(0.9) or v == pytest.approx(1.1) for v in values)
    assert all(w.startswith("10 % adverse") for w in s["warnings"] if "adverse" in w)


def test_heuristic_console_names_the_fraction_and_strapons(capsys, renamed, tmp_path):
    code, out, err = run(capsys, "heuristic", str(renamed), "--out", str(tmp_path / "h"),
                         *SHORT, "--set", "uncertainty.aero_fraction=0.4")
    assert code == 0, err
    text = "\n".join(out)
    assert "40 % adverse" in text and "25 %" not in text
    for name in ("alpha", "bravo_2"):
        # one verdict line per case names the strap-on and its minimum (report.console)
        assert sum(line.strip().startswith(f"{name}: ") and "(min " in line
                   for line in out) == 2


def test_heuristic_on_three_strapons(capsys, tmp_path):
    code, out, err = run(capsys, "heuristic", str(three_strapon_problem(tmp_path)),
                         "--out", str(tmp_path / "h"), *SHORT)
    assert code == 0, err
    s = summary(tmp_path / "h")
    assert set(s["bodies"]) == {"windward", "leeward", "third"}
    # leeward and third are mirror images about the pitch plane (y -> -y): their motion
    # mirrors to rounding, their clearance metric to the clearance computation's accuracy
    header, data = _csv(tmp_path / "h" / "trajectory_adverse.csv")
    col = {name.split(" [")[0]: k for k, name in enumerate(header)}
    np.testing.assert_allclose(data[:, col["leeward.y_L"]], -data[:, col["third.y_L"]],
                               atol=1e-9)
    np.testing.assert_allclose(data[:, col["leeward.z_L"]], data[:, col["third.z_L"]],
                               atol=1e-9)
    window = s["window_min_clearance_m"]
    for case in ("nominal", "adverse"):
        assert window[case]["leeward"] == pytest.approx(window[case]["third"], abs=1e-3)
    multipliers = s["heuristic_multipliers"]
    assert {n.split(".")[1] for n in multipliers} == {"windward", "leeward", "third"}


def test_simulate_on_renamed_strapons(capsys, renamed, tmp_path):
    code, out, err = run(capsys, "simulate", str(renamed), "--out", str(tmp_path / "s"),
                         *SHORT)
    assert code == 0, err
    assert set(summary(tmp_path / "s")["bodies"]) == {"alpha", "bravo_2"}
    assert any(line.strip().startswith("alpha: ") and "(min " in line and " s" in line
               for line in out)


def test_worst_case_on_three_renamed_strapons(capsys, tmp_path):
    """The worst-case study on three strap-ons none of which has a paper name."""
    problem = three_strapon_problem(tmp_path, {"windward": "w1", "leeward": "l2",
                                               "third": "t3"})
    box = ("[{parameter: strapons.t3.aero.multipliers.C_SF, low: 0.75, high: 1.25},"
           " {parameter: strapons.w1.aero.multipliers.C_SI, low: 0.75, high: 1.25}]")
    out = tmp_path / "wc"
    code, lines, err = run(capsys, "worst-case", str(problem), "--out", str(out), "--no-margin",
                           "--set", "simulation.t_final=0.6", "--set", "simulation.n_output=61",
                           "--set", "analysis.window=[0.4, 0.6]",
                           "--set", "uncertainty.aero=false",
                           "--set", f"uncertainty.parameters={box}",
                           # the VM: compiling this one-off model's outputs would cost CI a minute
                           "--set", "simulation.compiled=false")
    assert code == 0, err
    s = summary(out)
    assert set(s["bodies"]) == {"w1", "l2", "t3"}
    assert lines[0].startswith("worst case three_strapons: ")
    assert lines[-1] == f"-> {out}/summary.json"
    # one verdict line per strap-on, each named
    assert all(any(ln.strip().startswith(f"{n}: ") for ln in lines) for n in ("w1", "l2", "t3"))


def test_heuristic_ledger_names_the_renamed_strapons(renamed_heuristic):
    """assumptions.json and the summary's table: every entry, both choices, and
    the hazard metric of each renamed strap-on under each."""
    _, out = renamed_heuristic
    s = summary(out)
    ledger = json.loads((out / "assumptions.json").read_text())
    assert ledger["table"] == s["assumptions"]
    names = [r["assumption"] for r in s["assumptions"] if r["role"] == "file"]
    assert names == ["nozzle geometry", "dynamic pressure", "rate damping", "large-angle join"]
    for row in s["assumptions"]:
        if row["choice"] is None:
            continue
        for case in ("nominal", "adverse"):
            assert set(row[case]["bodies"]) == {"alpha", "bravo_2"}
            assert row[case]["min_clearance_m"] == min(
                b["min_clearance_m"] for b in row[case]["bodies"].values())
    file_rows = [r for r in s["assumptions"] if r["role"] == "file"]
    assert file_rows[0]["adverse"]["min_clearance_m"] == s["min_clearance_m"]
