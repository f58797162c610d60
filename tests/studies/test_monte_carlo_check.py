"""accuracy_check's comparison: which samples count, contact times, failures on one side.

The accurate re-run is replaced by fixed per-sample values (the comparison's
logic is under test here; the re-run itself in test_monte_carlo_rare.py).
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from sepcasadi.model.build import build_model
from sepcasadi.problem.loader import load_problem
from sepcasadi.studies import monte_carlo_check as mc
from sepcasadi.studies.monte_carlo_eval import ChunkResult
from tests.conftest import PROBLEMS

NAN = np.nan


def _chunk(clearance, t_contact, failed, t_pair=None) -> ChunkResult:
    """Contacts with the core at ``t_contact`` (NaN: none), the pair's at ``t_pair``;
    both strap-ons clear at 0.9 s."""
    c, tc = np.array(clearance, float), np.array(t_contact, float)
    tp = np.full((len(c), 1), NAN) if t_pair is None else np.array(t_pair, float)
    return ChunkResult(index=np.arange(len(c)), values=np.zeros((len(c), 1)), clearance=c,
                       t_clearance=np.full(c.shape, 0.5), t_contact=tc,
                       collision=np.isfinite(tc), parts=(), failed=tuple(failed),
                       log_weight=np.zeros(len(c)), t_core_contact=tc,
                       t_pair_contact=tp, t_clear=np.full(c.shape, 0.9))


@pytest.fixture()
def check(monkeypatch):
    problem = load_problem(PROBLEMS / "paper_4deg.yaml")
    ev = SimpleNamespace(problem=problem, model=build_model(problem), requirement_m=0.0)
    # reference: sample 0 clear, 1 in contact with the core at 1.30 s on strap-on 1, 2 failed
    c = np.array([[0.1, 0.2], [0.1, -0.01], [NAN, NAN]])
    tc = np.array([[NAN, NAN], [NAN, 1.30], [NAN, NAN]])
    ref = {"clearance": c, "t_clearance": np.full(c.shape, 0.5), "t_contact": tc,
           "collision": np.isfinite(tc), "t_core_contact": tc,
           "t_pair_contact": np.full((3, 1), NAN), "t_clear": np.full(c.shape, 0.9),
           "failed": np.array([False, False, True])}
    monkeypatch.setattr(mc, "accurate_clearances", lambda _ev, values: {
        k: v[:len(values)] for k, v in ref.items()})
    return lambda chunk: mc.accuracy_check(ev, chunk, len(chunk.index))


def test_the_same_numbers_are_within_tolerance(check):
    a = check(_chunk([[0.1, 0.2], [0.1, -0.01]], [[NAN, NAN], [NAN, 1.3001]], [None, None]))
    assert a.within_tolerance and a.n_compared == 2 and a.failed_mismatches == 0
    assert a.max_contact_time_diff_s == pytest.approx(1e-4)
    assert a.collision_flag_mismatches == 0 and a.max_clearance_diff_m == 0.0
    assert a.as_summary()["max_contact_time_diff_s"] == a.max_contact_time_diff_s


def test_a_contact_on_one_side_only_is_a_flag_mismatch_not_a_time(check):
    a = check(_chunk([[0.1, 0.2], [0.1, -0.01]], [[1.2, NAN], [NAN, NAN]], [None, None]))
    assert a.collision_flag_mismatches == 2 and a.max_contact_time_diff_s is None
    assert not a.within_tolerance


def test_a_sample_failing_on_one_side_only_is_counted_and_fails_the_check(check):
    # sample 2 fails only in the reference, sample 0 only in the run
    a = check(_chunk([[NAN, NAN], [0.1, -0.01], [0.3, 0.3]], [[NAN, NAN], [NAN, 1.3], [NAN, NAN]],
                     ["states not finite", None, None]))
    assert a.failed_mismatches == 2 and a.n_compared == 1
    assert a.collision_flag_mismatches == 0 and a.max_clearance_diff_m == 0.0
    assert not a.within_tolerance
    s = a.as_summary()
    assert s["failed_mismatches"] == 2 and s["n_compared"] == 1 and s["samples"] == 3


def test_a_pair_contact_on_one_side_only_is_a_class_mismatch(check):
    """After both are clear (1.27 s > 0.9 s) it is no failure: no flag differs, but
    the contact's class does; before (0.5 s) the sample's failure class differs too."""
    same = ([[0.1, 0.2], [0.1, -0.01]], [[NAN, NAN], [NAN, 1.3]], [None, None])
    after = check(_chunk(*same, t_pair=[[1.27], [NAN]]))
    assert after.collision_flag_mismatches == 0 and after.failure_class_mismatches == 0
    assert after.contact_class_mismatches == 1 and not after.within_tolerance
    before = check(_chunk(*same, t_pair=[[0.5], [NAN]]))
    assert before.collision_flag_mismatches == 2 and before.failure_class_mismatches == 1
    assert before.as_summary()["failure_class_mismatches"] == 1
