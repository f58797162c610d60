"""Monte Carlo on one machine: the backend ``auto`` picks from the compiled cache, and
several local workers run in this process's threads with the one-worker numbers."""

from __future__ import annotations

import numpy as np
import pytest

import sepcasadi.studies.monte_carlo_batch as batch
import sepcasadi.studies.monte_carlo_kernels as kernels
from sepcasadi.model.build import build_model
from sepcasadi.problem.loader import load_problem
from sepcasadi.runtime.compiler import find_compiler
from sepcasadi.studies.monte_carlo import MonteCarloOptions, execution, run_monte_carlo
from tests.conftest import PROBLEMS

PAPER = PROBLEMS / "paper_4deg.yaml"


class _FakeCompiler:
    path, version = "/usr/bin/fake-cc", "fake-cc 1.0"


def test_auto_takes_the_cached_kernels_at_any_n(monkeypatch):
    monkeypatch.setattr(batch, "find_compiler", lambda: _FakeCompiler())
    small = batch.AUTO_COMPILE_N - 1
    assert batch.resolve_backend("auto", small) == "vm"  # a compile would not pay back
    assert batch.resolve_backend("auto", small, cached=True) == "rk4"
    assert batch.resolve_backend("auto", 1, cached=True) == "rk4"
    assert batch.resolve_backend("auto", batch.AUTO_COMPILE_N) == "rk4"
    assert batch.resolve_backend("vm", 10**6, cached=True) == "vm"  # asked for: kept
    monkeypatch.setattr(batch, "find_compiler", lambda: None)
    assert batch.resolve_backend("auto", 10**6, cached=True) == "vm"  # nothing to run it


def test_kernel_marker_is_found_once_recorded_and_only_for_that_model(monkeypatch, tmp_path):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    monkeypatch.setattr(kernels, "find_compiler", lambda: _FakeCompiler())
    problem = load_problem(PAPER)
    model = build_model(problem)
    assert not kernels.kernels_cached(model, problem.simulation)
    kernels.record_kernels(model, problem.simulation)
    assert kernels.kernels_cached(model, problem.simulation)
    longer = problem.simulation.model_copy(update={"t_final": problem.simulation.t_final + 0.1})
    assert not kernels.kernels_cached(model, longer)  # another grid: other kernels
    monkeypatch.setattr(kernels, "find_compiler", lambda: None)
    assert not kernels.kernels_cached(model, problem.simulation)


def test_local_workers_run_in_threads_up_to_the_cores():
    two = MonteCarloOptions(workers=2)
    assert execution(two, "rk4", cores=2) == "threads"
    assert execution(two, "vm", cores=2) == "dask"  # no thread map on the CVODES path
    assert execution(MonteCarloOptions(workers=3), "rk4", cores=2) == "dask"
    assert execution(MonteCarloOptions(workers=2, scheduler="tcp://x:8786"), "rk4",
                     cores=2) == "dask"
    assert execution(MonteCarloOptions(), "rk4", cores=2) == "serial"


@pytest.fixture(scope="module")
def paper_rk4():
    """The paper's dispersions on the rk4 backend, one worker (compiles once if cold)."""
    if find_compiler() is None:
        pytest.skip("no C compiler")
    problem = load_problem(PAPER)
    opts = MonteCarloOptions(n=40, chunk=16, backend="rk4", check=0, importance=0)
    return problem, opts, run_monte_carlo(problem, opts)


@pytest.mark.slow
def test_two_threads_give_the_one_worker_numbers(paper_rk4):
    problem, opts, one = paper_rk4
    two = run_monte_carlo(problem, MonteCarloOptions(**{**opts.__dict__, "workers": 2}))
    assert one.execution == "serial" and two.execution == "threads"
    np.testing.assert_array_equal(two.index, one.index)
    np.testing.assert_array_equal(two.values, one.values)
    for key in ("clearance_by_strapon", "t_clearance_by_strapon", "t_contact_by_strapon",
                "collision_by_strapon"):
        np.testing.assert_array_equal(getattr(two, key), getattr(one, key))
    assert two.parts == one.parts and two.failed == one.failed


@pytest.mark.slow
def test_auto_at_small_n_uses_the_compiled_kernels_once_cached(paper_rk4):
    """After a run has built them (the fixture), ``auto`` takes rk4 at n = 5, far below
    AUTO_COMPILE_N, with no compile to report and the rk4 numbers."""
    problem, opts, one = paper_rk4
    small = run_monte_carlo(problem, MonteCarloOptions(n=5, chunk=16, check=0, importance=0))
    assert small.backend == "rk4" and small.compile_s is None
    np.testing.assert_array_equal(small.clearance_by_strapon, one.clearance_by_strapon[:5])
