"""The Python API: the README example runs as written, imports stay light, figures
draw onto given Axes, and the metric's gradient agrees with finite differences."""

from __future__ import annotations

import os
import re
import subprocess
import sys

import numpy as np
import pytest
from matplotlib.figure import Figure

import sepcasadi as sc
from sepcasadi.errors import ProblemError
from sepcasadi.problem import loader
from tests.conftest import PROBLEMS, ROOT

TWO_BODY = PROBLEMS / "verification" / "two_body.yaml"
SHORT = PROBLEMS / "verification" / "worst_case_short.yaml"


def _env() -> dict[str, str]:
    """This checkout's package first on the path; no display needed."""
    path = os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    return {**os.environ, "MPLBACKEND": "Agg", "PYTHONPATH": path}


def _python(code: str, cwd=ROOT, timeout: float = 300) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", code], cwd=cwd, env=_env(),
                          capture_output=True, text=True, timeout=timeout)


def test_readme_example_runs_as_written():
    readme = (ROOT / "README.md").read_text()
    section = readme[readme.index("## Python API"):]
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    done = _python(code)
    assert done.returncode == 0, done.stderr[-2000:]
    assert "adverse" in done.stdout


def test_quickstart_example_runs(tmp_path):
    done = subprocess.run([sys.executable, str(ROOT / "examples" / "quickstart.py"),
                           str(tmp_path)], env=_env(), capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    assert (tmp_path / "clearance.png").stat().st_size > 0


def test_import_is_light():
    done = _python("import sys, sepcasadi\n"
                   "heavy = [m for m in ('casadi', 'matplotlib', 'pandas') if m in sys.modules]\n"
                   "print(heavy, sorted(sepcasadi.__all__)[:3])")
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("[]")


def test_nothing_switches_the_matplotlib_backend():
    modules = ["sepcasadi.report.figures", "sepcasadi.report.tornado", "sepcasadi.report.paper",
               "sepcasadi.report.nominal", "sepcasadi.report.worst_case", "sepcasadi.cli",
               "sepcasadi.api"]
    done = _python("import matplotlib\nmatplotlib.use('pdf')\n"
                   + "".join(f"import {m}\n" for m in modules)
                   + "print(matplotlib.get_backend())")
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "pdf"
    sources = [p for p in (ROOT / "sepcasadi").rglob("*.py") if "matplotlib.use(" in p.read_text()]
    assert sources == []


def test_studies_never_import_report_or_matplotlib():
    done = _python("import sys\nimport sepcasadi.studies.nominal, sepcasadi.studies.paper\n"
                   "print([m for m in sys.modules if m.startswith(('matplotlib',"
                   " 'sepcasadi.report'))])")
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "[]"


def test_overrides_as_a_dict_equal_the_set_strings():
    by_dict = sc.load_problem(TWO_BODY, {"core.mass": 9000.0, "forces.springs": True,
                                         "core.cg_L": [0.0, 0.0, 0.05], "name": "renamed-2"})
    by_set = loader.load_problem(TWO_BODY, ["core.mass=9000.0", "forces.springs=true",
                                            "core.cg_L=[0.0, 0.0, 0.05]", "name=renamed-2"])
    assert by_dict == by_set
    assert by_dict.core.mass == 9000.0 and by_dict.name == "renamed-2"


def test_bad_override_key_is_a_problem_error():
    with pytest.raises(ProblemError, match="ghost"):
        sc.load_problem(TWO_BODY, {"strapons.ghost.mass": 1.0})


@pytest.fixture(scope="module")
def two_body():
    problem = sc.load_problem(TWO_BODY)
    return problem, sc.simulate(problem)


def test_trajectory_frame_holds_every_history_with_units(two_body):
    _, traj = two_body
    frame = sc.trajectory_frame(traj)
    names = list(traj.model.states.names) + list(traj.model.output_table.names)
    assert list(frame.columns) == names
    np.testing.assert_array_equal(frame.index.to_numpy(), traj.t)
    np.testing.assert_array_equal(frame.to_numpy(), np.column_stack([traj.x, traj.y]))
    assert frame.attrs["units"][names[0]] == traj.unit(names[0])


def test_figures_draw_onto_the_given_axes(two_body):
    _, traj = two_body
    fig = Figure()
    ax = fig.add_subplot()
    assert sc.figures.clearance(traj, ax=ax) is fig
    np.testing.assert_array_equal(ax.lines[0].get_ydata(), traj[sc.names.clearance("booster")])
    pair = Figure().subplots(1, 2)
    assert sc.figures.lateral_gap({"a": traj, "b": traj}, axes=pair) is pair[0].get_figure()
    assert len(pair[0].lines) == 2
    with pytest.raises(ValueError, match="2 panel"):
        sc.figures.lateral_gap(traj, axes=[ax])
    assert isinstance(sc.figures.trace(traj), Figure)


def test_simulate_takes_parameters_by_name(two_body):
    problem, _ = two_body
    moved = sc.simulate(problem, parameters={"core.mass": 9000.0})
    reference = sc.simulate(sc.load_problem(TWO_BODY, {"core.mass": 9000.0}))
    np.testing.assert_array_equal(moved.p, reference.p)
    with pytest.raises(ProblemError, match="core.mas"):
        sc.simulate(problem, parameters={"core.mas": 1.0})


def test_clearance_gradient_matches_central_differences_of_simulate():
    """The headline hazard metric as ``value``; AD through the integrator of its sampled
    form against differences of independent runs."""
    from sepcasadi.runtime.hazard import hazard_metric
    from sepcasadi.runtime.metrics import window_metric

    problem = sc.load_problem(SHORT, {"simulation.rtol": 1e-12, "simulation.atol": 1e-12})
    names = ["strapons.windward.aero.multipliers.C_SF", "strapons.windward.mass"]
    model = sc.build_model(problem)
    sens = sc.clearance_gradient(problem, names, strapon="windward", model=model)
    assert sens.output == sc.names.clearance("windward")

    def hazard(name: str, value: float):
        return hazard_metric(sc.simulate(problem, model, {name: value})).body("windward")

    p0 = model.params.nominal()
    ref_traj = sc.simulate(problem, model)
    ref = hazard_metric(ref_traj).body("windward")
    assert sens.value == pytest.approx(ref.min_clearance_m, abs=1e-9)
    assert sens.t_s == pytest.approx(ref.t_min_clearance_s, abs=1e-9)
    assert sens.grid_value == pytest.approx(ref.grid_min_clearance_m, abs=1e-9)
    assert sens.collision == ref.collision and sens.verdict == ref.verdict
    window = window_metric(model, problem.analysis.window, ["windward"]).evaluate(ref_traj)
    assert sens.window_min_clearance_m == pytest.approx(window.value, abs=1e-12)
    for name, h in zip(names, (1e-2, 1.0), strict=True):
        x = p0[model.params.index(name)]
        fd = (hazard(name, x + h).grid_min_clearance_m
              - hazard(name, x - h).grid_min_clearance_m) / (2 * h)
        assert sens.gradient[name] == pytest.approx(fd, rel=1e-4, abs=1e-10)
    with pytest.raises(ProblemError, match="no model parameter"):
        sc.clearance_gradient(problem, ["strapons.windward.mas"], model=model)
