"""The one verdict on whole runs: pair contacts classified and named (runtime/verdict.py)."""

from __future__ import annotations

import numpy as np
import pytest

from sepcasadi import names
from sepcasadi.model.build import build_model
from sepcasadi.problem.loader import load_problem
from sepcasadi.runtime.hazard import hazard_metric
from sepcasadi.runtime.simulate import simulate
from tests.conftest import PROBLEMS

PAIR = PROBLEMS / "verification" / "pair_before_clear.yaml"


def _run(path, **overrides):
    problem = load_problem(path, [f"{k}={v}" for k, v in overrides.items()])
    model = build_model(problem)
    return simulate(model, model.params.nominal(), problem.simulation)


def _hazard(path, **overrides):
    traj = _run(path, **overrides)
    return traj, hazard_metric(traj)


@pytest.mark.parametrize("rule", ["report", "failure"])
def test_pair_contact_alongside_the_core_is_a_failure_under_either_rule(rule):
    traj, h = _hazard(PAIR, **{"analysis.pair_contact": rule})
    assert h.collision and h.verdict == "collision"
    (c,) = h.contacts
    assert (c.body, c.partner, c.contact_class, c.failure) == (
        "booster", "second", "pair_before_clear", True)
    # neither strap-on ever touches the core, and neither is clear of it
    assert all(b.t_clear_s is None and b.min_clearance_m > 0 for b in h.bodies)
    for b in h.bodies:  # each sees the contact, with the other as its partner
        (mine,) = b.contacts
        assert b.collision and mine.partner == ({"booster", "second"} - {b.name}).pop()
    assert c.depth_m < 0 and "second" in h.reason


def test_pair_contact_time_against_a_fine_grid():
    """Refined between 5 ms samples; bracketed by the first sample in contact on 0.25 ms."""
    _, h = _hazard(PAIR)
    fine = _run(PAIR, **{"simulation.n_output": 4001})
    c = fine[names.clearance("booster", "second")]
    k = int(np.argmax(c <= 0))
    assert 0 < k and fine.t[k - 1] <= h.contacts[0].t_s <= fine.t[k]
    assert h.contacts[0].depth_m == pytest.approx(float(c.min()), abs=2e-4)
