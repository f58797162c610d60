"""The model's clearances against the independent numpy ones of the benchmark baseline.

``benchmarks/numpy_model/clearance.py`` computes the clearance histories from
the definition (station spheres, parabolic refinement, exact distance to the
meridian profile) in numpy, vectorised over time, with another inside test
than the CasADi model's (a radius function instead of ray crossings). Here
both are evaluated on the same states: a trajectory of the paper problem,
states with strap-ons pushed into the core and turned (negative clearances,
every feature pair), a core with a skirt instead of a nozzle, and three
strap-ons. They must agree to 1e-9 m (measured: ~1e-14 m).
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from sepcasadi import names
from sepcasadi.model.build import build_model
from sepcasadi.problem.loader import load_problem
from sepcasadi.runtime.simulate import simulate
from tests.conftest import PROBLEMS
from tests.physics.test_baseline_agreement import nm

TOL_M = 1e-9


def _casadi_clearances(model, X: np.ndarray, p: np.ndarray) -> dict:
    Y = np.array(model.outputs.map(X.shape[0])(np.zeros((1, X.shape[0])), X.T, ca.DM(p))).T
    tab, out = model.output_table, {}
    for i, s in enumerate(model.strapon_names):
        out[(s, "core")] = Y[:, tab.index(names.clearance(s))]
        for o in model.strapon_names[i + 1:]:
            out[(s, o)] = Y[:, tab.index(names.clearance(s, o))]
    return out


def _assert_agree(problem, model, X: np.ndarray) -> dict:
    p = model.params.nominal()
    ours = nm.ClearancesNp.from_model(problem, model, p)(X)
    ref = _casadi_clearances(model, X, p)
    assert set(ours) == set(ref)
    for key, c in ref.items():
        assert np.abs(ours[key] - c).max() <= TOL_M, key
    return ref


def _pushed_in(x0: np.ndarray, n_body: int, seed: int, n: int = 60) -> np.ndarray:
    """States with every strap-on moved (up to 0.8 m, towards the core too) and turned."""
    rng = np.random.default_rng(seed)
    X = np.tile(x0, (n, 1))
    for i in range(1, n_body):
        k = nm.N_STATE * i
        X[:, k:k + 3] += rng.uniform(-0.8, 0.8, (n, 3)) * [4.0, 1.0, 1.0]
        q = rng.normal(size=(n, 4)) * [0.0, 0.3, 0.3, 0.3] + [1.0, 0.0, 0.0, 0.0]
        X[:, k + 6:k + 10] = q
    return X


def test_trajectory_clearances_agree(estimate_problem):
    model = build_model(estimate_problem)
    traj = simulate(model, model.params.nominal(), estimate_problem.simulation)
    ref = _assert_agree(estimate_problem, model, traj.x)
    c = ref[("windward", "core")]
    assert c.min() < -0.2 < 0.5 < c.max()  # the windward strap-on noses into the nozzle


@pytest.mark.parametrize("overrides", [
    (), ("core.surface.aft_radius=0.8",),  # a skirt: the profile is not convex
], ids=["nozzle", "skirt"])
def test_clearances_agree_at_pushed_in_states(paper_problem, overrides):
    problem = load_problem(PROBLEMS / "paper_4deg.yaml", overrides) if overrides \
        else paper_problem
    model = build_model(problem)
    x0 = np.array(model.x0(ca.DM(model.params.nominal()))).ravel()
    ref = _assert_agree(problem, model, _pushed_in(x0, len(model.body_names), seed=4))
    core = np.concatenate([ref[(s, "core")] for s in model.strapon_names])
    assert core.min() < -0.3 and core.max() > 0.3  # overlapping and apart


def test_three_strapons_agree(tmp_path):
    from tests.cli.helpers import three_strapon_problem

    problem = load_problem(three_strapon_problem(tmp_path))
    model = build_model(problem)
    x0 = np.array(model.x0(ca.DM(model.params.nominal()))).ravel()
    ref = _assert_agree(problem, model, _pushed_in(x0, 4, seed=7, n=30))
    assert len(ref) == 6  # three to the core, three pairs
