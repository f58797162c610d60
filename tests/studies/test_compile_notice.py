"""A cold compile is shown while it runs and noted with its time; a warm cache is silent."""

from __future__ import annotations

import pytest

import sepcasadi.studies.compile_notice as notice
from sepcasadi.model.build import build_model
from sepcasadi.problem.loader import load_problem
from sepcasadi.report.progress import CancellableProgress
from sepcasadi.runtime.compiler import find_compiler
from sepcasadi.runtime.progress import SILENT, timed_step
from tests.conftest import PROBLEMS


class _Recorder:
    """A Progress recording bars and notes."""

    def __init__(self):
        self.bars, self.notes = [], []

    def task(self, label, total=None):
        bar = {"label": label, "total": total, "closed": False}
        self.bars.append(bar)

        class _Bar:
            def update(self, n=1):
                pass

            def close(self):
                bar["closed"] = True

        return _Bar()

    def note(self, text):
        self.notes.append(text)


def test_timed_step_shows_a_bar_then_notes_the_seconds():
    rec = _Recorder()
    done = timed_step(CancellableProgress(rec, lambda: False), "compiling the kernels")
    assert rec.bars == [{"label": "compiling the kernels", "total": None, "closed": False}]
    seconds = done()
    assert rec.bars[0]["closed"] and seconds >= 0.0
    assert rec.notes == [f"compiling the kernels: {seconds:.0f} s"]
    timed_step(SILENT, "nothing shown")()  # the silent Progress takes notes too


@pytest.fixture(scope="module")
def model_and_outputs():
    problem = load_problem(PROBLEMS / "paper_1p2deg.yaml")
    model = build_model(problem)
    return model, tuple(model.output_table.names[:3])


def test_cold_cache_opens_the_compile_bar(monkeypatch, tmp_path, model_and_outputs):
    if find_compiler() is None:
        pytest.skip("no C compiler")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))  # an empty cache: a miss
    rec = _Recorder()
    done = notice.compile_step(rec, "the worst-case evaluator", *model_and_outputs, True)
    assert [b["label"] for b in rec.bars] == ["compiling the worst-case evaluator "
                                              "(one-off, cached)"]
    seconds = done()
    assert rec.notes == [f"compiling the worst-case evaluator (one-off, cached): "
                         f"{seconds:.0f} s"]


def test_warm_cache_or_vm_shows_nothing(monkeypatch, model_and_outputs):
    rec = _Recorder()
    monkeypatch.setattr(notice, "backend_cached", lambda model, rows: True)
    assert notice.compile_step(rec, "x", *model_and_outputs, True)() is None
    monkeypatch.setattr(notice, "backend_cached", lambda model, rows: False)
    assert notice.compile_step(rec, "x", *model_and_outputs, False)() is None  # the VM
    assert rec.bars == [] and rec.notes == []
