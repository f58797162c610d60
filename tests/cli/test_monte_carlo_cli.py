"""``sepcasadi monte-carlo``: wired to the study, its report and console; Ctrl-C partial."""

from __future__ import annotations

import csv
import re
import signal

import numpy as np
import pytest

from sepcasadi.model.build import build_model
from sepcasadi.problem.loader import load_problem
from sepcasadi.studies import monte_carlo
from sepcasadi.studies.dispersion import DispersionPlan
from tests.cli.helpers import run, summary
from tests.conftest import PROBLEMS

GAP = PROBLEMS / "verification" / "mc_gap.yaml"
# the estimate reading: at its nominal the strap-ons touch each other after both are clear
PAPER = PROBLEMS / "paper_4deg_estimate.yaml"


def test_monte_carlo_command(capsys, tmp_path):
    out = tmp_path / "mc"
    code, lines, err = run(capsys, "monte-carlo", str(GAP), "--out", str(out), "-n", "20",
                           "--seed", "3", "--set", "dispersions.requirement_m=0.06")
    assert code == 0, err
    s = summary(out)
    assert s["command"] == "monte-carlo" and s["n"] == 20 and not s["partial"]
    assert s["overrides"] == {"dispersions.requirement_m": 0.06}
    assert (out / "samples.csv").is_file()
    assert s["p_failure"]["method"] in ("plain", "importance")
    assert s["p_failure"]["ci95"] is None or s["p_failure"]["ci95"][0] < s["p_failure"]["ci95"][1]
    assert any(line.startswith("p_failure = ") and f"by {s['p_failure']['method']}" in line
               for line in lines)
    assert lines[0].startswith("20 samples") and lines[-1] == f"-> {out}/summary.json"


def test_ctrl_c_writes_what_finished_marked_partial(capsys, monkeypatch, tmp_path):
    real = monte_carlo.run_monte_carlo

    def interrupted(problem, options, progress, source):
        try:
            signal.raise_signal(signal.SIGINT)
        except KeyboardInterrupt:
            pass  # as the study does: it keeps the chunks that finished
        return real(problem, options, source=source)

    monkeypatch.setattr(monte_carlo, "run_monte_carlo", interrupted)
    out = tmp_path / "mc"
    code, lines, err = run(capsys, "monte-carlo", str(GAP), "--out", str(out), "-n", "10")
    assert code == 130
    assert len(err) == 1 and "partial" in err[0]
    assert summary(out)["command"] == "monte-carlo"


def test_samples_csv_headers_carry_units_and_the_failure_class(capsys, tmp_path):
    out = tmp_path / "mc"
    code, _, err = run(capsys, "monte-carlo", str(GAP), "--out", str(out), "-n", "20",
                       "--seed", "3", "--set", "dispersions.requirement_m=0.06")
    assert code == 0, err
    with (out / "samples.csv").open(newline="") as fh:
        rows = list(csv.reader(fh))
    head = rows[0]
    assert all(re.fullmatch(r".+ \[[^\]]+\]", h) for h in head), head
    assert "booster.min_clearance_m [m]" in head and "booster.t_first_contact_s [s]" in head
    s = summary(out)
    by_class = [r[head.index("failure_class [-]")] for r in rows[1:]]
    # mc_gap has no contact: each failure is the requirement's
    assert by_class.count("requirement") == s["collisions"] > 0
    assert set(by_class) <= {"none", "requirement"}
    assert sum(c["count"] for c in s["failures_by_class"].values()) == s["collisions"]
    assert s["failures_by_class"]["requirement"]["count"] == s["collisions"]
    assert s["definitions"]["requirement_m"] == 0.06


# slow: its one failing sample (< 30 failures) starts the rare-failure search (FORM, ~100 s);
# the study-level test (tests/studies/test_monte_carlo_nominal.py) checks the rule by default
@pytest.mark.slow
@pytest.mark.parametrize("rule", ["report", "failure"])
def test_pair_contact_after_clear_fails_only_with_the_set_rule(capsys, monkeypatch, tmp_path,
                                                               rule):
    """The estimate reading at the nominal: leeward touches windward at 1.27 s after both
    are clear."""
    nominal = build_model(load_problem(PAPER)).params.nominal()
    monkeypatch.setattr(DispersionPlan, "samples", lambda self, seed, a, b: np.tile(
        nominal[list(self.indices)], (b - a, 1)))
    out = tmp_path / rule
    code, lines, err = run(capsys, "monte-carlo", str(PAPER), "--out", str(out), "-n", "1",
                           "--set", f"analysis.pair_contact={rule}")
    assert code == 0, err
    s = summary(out)
    lee = s["bodies"]["leeward"]
    assert s["pair_after_clear"] == {"samples": 1, "failure": rule == "failure"}
    assert lee["collision"] is (rule == "failure")
    assert lee["failures_by_class"]["pair_after_clear"] == (1 if rule == "failure" else 0)
    assert s["bodies"]["windward"]["failures_by_class"]["core"] == 1
    assert s["failures_by_class"]["core"]["count"] == 1 == s["collisions"]
    with (out / "samples.csv").open(newline="") as fh:
        row = dict(zip(*list(csv.reader(fh)), strict=True))
    assert row["leeward-windward.contact_class [-]"] == "pair_after_clear"
    assert row["leeward.first_contact_partner [-]"] == "windward"
    assert row["windward.first_contact_partner [-]"] == "core"
    assert any("after both are clear: 1" in line for line in lines)
