"""``sepcasadi monte-carlo``: wired to the study, its report and console; Ctrl-C partial."""

from __future__ import annotations

import signal

from sepcasadi.studies import monte_carlo
from tests.cli.helpers import run, summary
from tests.conftest import PROBLEMS

GAP = PROBLEMS / "verification" / "mc_gap.yaml"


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
