"""Monte Carlo: reproducible samples, a known probability, exact intervals, bad input."""

from __future__ import annotations

import numpy as np
import pytest

from sepcasadi.errors import ProblemError
from sepcasadi.problem.loader import load_problem, parse_yaml, read_with_base, validate
from sepcasadi.studies.monte_carlo import MonteCarloOptions, run_monte_carlo
from sepcasadi.studies.monte_carlo_stats import collision_probability
from tests.conftest import PROBLEMS
from tests.helpers import interrupt_chunk

GAP = PROBLEMS / "verification" / "mc_gap.yaml"


@pytest.fixture(scope="module")
def gap_problem():
    return load_problem(GAP)


def _opts(**kw) -> MonteCarloOptions:
    """The VM backend (no compile in CI), no accuracy re-run or importance unless asked."""
    return MonteCarloOptions(**{"backend": "vm", "check": 0, "importance": 0, **kw})


@pytest.fixture(scope="module")
def reference(gap_problem):
    return run_monte_carlo(gap_problem, _opts(n=60, chunk=60))


@pytest.mark.parametrize("chunk", [1, 7, 32])
def test_same_seed_same_samples_whatever_the_chunking(gap_problem, reference, chunk):
    other = run_monte_carlo(gap_problem, _opts(n=60, chunk=chunk))
    np.testing.assert_array_equal(other.values, reference.values)
    np.testing.assert_array_equal(other.clearance_by_strapon, reference.clearance_by_strapon)


def test_dask_local_cluster_gives_the_same_samples(gap_problem, reference):
    pytest.importorskip("distributed")
    on_dask = run_monte_carlo(gap_problem, _opts(n=60, chunk=9, workers=2))
    np.testing.assert_array_equal(on_dask.index, reference.index)
    np.testing.assert_array_equal(on_dask.values, reference.values)
    np.testing.assert_array_equal(on_dask.clearance_by_strapon, reference.clearance_by_strapon)


def test_another_seed_gives_other_samples(gap_problem, reference):
    other = run_monte_carlo(gap_problem, _opts(n=60, seed=12, chunk=60))
    assert not np.array_equal(other.values, reference.values)


def test_known_collision_probability_is_covered(gap_problem):
    """p = P(z - 1 < 0.05) = 0.25 exactly for z ~ U(1.0, 1.2): the interval covers it."""
    res = run_monte_carlo(gap_problem, _opts())
    z = res.values[:, 0]
    # the metric is the initial surface gap, independently of the study's bookkeeping
    np.testing.assert_allclose(res.clearance, z - 1.0, atol=1e-9)
    assert not res.collision_by_strapon.any()  # no contact: the requirement decides
    lo, hi = res.stats.p_collision_ci95
    assert lo < 0.25 < hi
    sd = np.sqrt(0.25 * 0.75 / res.stats.n)
    assert abs(res.stats.p_collision - 0.25) < 3 * sd
    assert res.stats.collisions == int(np.count_nonzero(z - 1.0 < 0.05))


def test_intervals_against_reference_values():
    """Clopper-Pearson 5/100: [0.01643, 0.11284]; 0/100 one-sided: 1 - 0.05**(1/100)."""
    p, (lo, hi), _ = collision_probability(5, 100)
    assert p == 0.05
    assert lo == pytest.approx(0.01643, abs=2e-5) and hi == pytest.approx(0.11284, abs=2e-5)
    _, (lo0, _), upper0 = collision_probability(0, 100)
    assert lo0 == 0.0 and upper0 == pytest.approx(1 - 0.05 ** (1 / 100), rel=1e-9)


def test_interrupt_returns_what_finished_marked_partial(gap_problem, monkeypatch):
    interrupt_chunk(monkeypatch, 3)
    res = run_monte_carlo(gap_problem, _opts(n=50, chunk=10))
    assert res.partial and res.stats.n == 20
    np.testing.assert_array_equal(res.index, np.arange(20))


@pytest.mark.parametrize("entry, message", [
    ('{parameters: ["strapons.booster.cg_L[2]"], distribution: normal}', "sigma"),
    ('{parameters: ["strapons.booster.ghost"], distribution: uniform, low: 0, high: 1}',
     "unknown model parameter"),
    ('{parameters: [strapons.booster.mass], distribution: uniform, low: -1.5, high: 0,'
     ' relative: true}', "non-physical"),
    ('{parameters: [strapons.booster.mass], distribution: normal, sigma: 1, scales: [1, 2]}',
     "scales"),
    ('{parameters: [strapons.booster.mass], distribution: uniform, low: 1, high: 0}', "low"),
])
def test_malformed_dispersions_are_one_line_errors(entry, message):
    data = read_with_base(GAP)
    data["dispersions"]["entries"] = [parse_yaml(entry)]
    with pytest.raises(ProblemError, match=message) as info:
        run_monte_carlo(validate(data, GAP), _opts(n=2))
    assert "\n" not in str(info.value)


def test_zero_samples_is_bad_input(gap_problem):
    with pytest.raises(ProblemError, match="at least 1"):
        run_monte_carlo(gap_problem, _opts(n=0))
