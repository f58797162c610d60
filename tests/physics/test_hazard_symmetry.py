"""Mirror symmetry of the hazard metric: mirrored strap-ons get the same metric.

``problems/verification/mirror.yaml`` is its own mirror image (z -> -z, every
force on; ``test_symmetry.py`` checks the file and the motion). The clearance
is a distance between surfaces, so it is mirror-invariant, and so are the
events the hazard metric is built from (end of spring stroke, clear of the
core, first contact): the two strap-ons' metrics must agree to the motion's
symmetry (measured: identical to the last bit, times to 1e-15 s).
"""

from __future__ import annotations

import pytest

from sepcasadi.model.build import build_model
from sepcasadi.problem.loader import load_problem
from sepcasadi.runtime.hazard import hazard_metric
from sepcasadi.runtime.simulate import simulate
from tests.conftest import PROBLEMS

FIELDS_M = ("min_clearance_m", "clearance_at_clear_m", "initial_clearance_m",
            "grid_min_clearance_m")
FIELDS_S = ("t_min_clearance_s", "t_release_s", "t_clear_s", "t_first_contact_s")


def test_mirrored_strapons_have_the_same_hazard_metric():
    problem = load_problem(PROBLEMS / "verification" / "mirror.yaml")
    model = build_model(problem)
    metric = hazard_metric(simulate(model, model.params.nominal(), problem.simulation))
    lee, wind = metric.body("leeward"), metric.body("windward")
    assert lee.t_clear_s is not None and lee.t_release_s > 0  # both events happen
    assert lee.parts == wind.parts and lee.collision == wind.collision
    for f in FIELDS_M:
        assert getattr(lee, f) == pytest.approx(getattr(wind, f), abs=1e-12), f
    for f in FIELDS_S:
        a, b = getattr(lee, f), getattr(wind, f)
        assert (a is None) == (b is None), f
        if a is not None:
            assert a == pytest.approx(b, abs=1e-12), f
