"""summary.json records the overrides; the console states the answer; --quiet is quiet."""

from __future__ import annotations

import io
import json

from sepcasadi.report.progress import TqdmProgress, terminal_progress
from sepcasadi.runtime.progress import SILENT
from tests.cli.helpers import run, summary
from tests.conftest import PROBLEMS

TWO_BODY = PROBLEMS / "verification" / "two_body.yaml"


def test_overrides_are_recorded_and_applied(capsys, tmp_path):
    out = tmp_path / "s"
    code, _, err = run(capsys, "simulate", str(TWO_BODY), "--out", str(out),
                       "--set", "core.mass=9000", "--set", "forces.springs=false",
                       "--set", "core.mass=9500")
    assert code == 0, err
    assert summary(out)["overrides"] == {"core.mass": 9500, "forces.springs": False}
    params = json.loads((out / "params.json").read_text())
    assert params["core.mass"]["value"] == 9500.0


def test_no_overrides_is_an_empty_mapping(capsys, tmp_path):
    code, _, _ = run(capsys, "simulate", str(TWO_BODY), "--out", str(tmp_path / "s"))
    assert code == 0 and summary(tmp_path / "s")["overrides"] == {}


def test_console_gives_each_strapon_its_metric_and_time(capsys, tmp_path):
    code, out, _ = run(capsys, "simulate", str(TWO_BODY), "--out", str(tmp_path / "s"))
    s = summary(tmp_path / "s")
    body = s["bodies"]["booster"]
    assert code == 0
    assert out[0].startswith("simulate verification_two_body: clear, min clearance")
    line = next(x for x in out if x.startswith("  booster: "))
    assert line.startswith(f"  booster: clear of the core (min {body['min_clearance_m']:.4f} m "
                           f"at {body['t_min_clearance_s']:.3f} s, {body['parts'][0]} vs core "
                           f"{body['parts'][1]})")
    assert "not clear by t_final" in line  # bodies at rest never pass the core
    assert out[-1] == f"-> {tmp_path / 's'}/summary.json"
    assert len(out) <= 6


def test_quiet_prints_nothing(capsys, tmp_path):
    code, out, err = run(capsys, "simulate", str(TWO_BODY), "--out", str(tmp_path / "s"),
                         "--quiet")
    assert code == 0 and out == [] and err == []
    assert (tmp_path / "s" / "summary.json").is_file()


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_progress_only_on_a_terminal_and_not_quiet():
    assert terminal_progress(quiet=False, stream=io.StringIO()) is SILENT
    assert terminal_progress(quiet=True, stream=_Terminal()) is SILENT
    assert isinstance(terminal_progress(quiet=False, stream=_Terminal()), TqdmProgress)


def test_tqdm_bars_write_their_label_to_the_stream():
    stream = _Terminal()
    bar = TqdmProgress(stream).task("corners", total=4)
    for _ in range(4):
        bar.update(1)
    bar.close()
    assert "corners" in stream.getvalue()


HAZARD_KEYS = {"collision", "min_clearance_m", "t_min_clearance_s", "parts",
               "clearance_at_clear_m", "initial_clearance_m", "t_release_s", "t_clear_s",
               "t_first_contact_s"}


def test_summary_carries_the_hazard_metric(capsys, tmp_path):
    """simulate's headline is the hazard metric (from release until clear), per strap-on."""
    problem = PROBLEMS / "verification" / "hazard_reapproach.yaml"
    code, _, err = run(capsys, "simulate", str(problem), "--out", str(tmp_path / "s"),
                       "--quiet")
    assert code == 0, err
    s = summary(tmp_path / "s")
    assert {"collision", "min_clearance_m", "t_first_contact_s", "bodies"} <= set(s)
    for body in s["bodies"].values():
        assert HAZARD_KEYS <= set(body)
        # the re-approach case: after release the clearance dips below the initial gap
        assert body["t_release_s"] < body["t_min_clearance_s"] < body["t_clear_s"]
        assert body["min_clearance_m"] < body["initial_clearance_m"] - 0.05
    assert s["min_clearance_m"] == min(b["min_clearance_m"] for b in s["bodies"].values())
