"""The compiled output map and the buffered Simulator against CasADi's VM.

``simulate`` evaluates every output on the grid in one C call
(:func:`~sepcasadi.runtime.compiled.compiled_output_map`) and runs its three
Functions in caller-owned buffers; both are claimed to give the VM's values
to the last bit. Checked on a paper trajectory, for the selections that
replace C99 ``fmin``/``fmax`` (NaN and infinite operands included; the sign
of a zero result may differ, as C99 allows and as no output can tell), and
for an integrator failure through the buffers.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from sepcasadi.errors import IntegrationError
from sepcasadi.model.build import build_model
from sepcasadi.problem.loader import load_problem
from sepcasadi.runtime.compiled import output_map_sources
from sepcasadi.runtime.compiler import cached_library, find_compiler
from sepcasadi.runtime.settings import IntegratorSettings
from sepcasadi.runtime.simulate import _run, make_integrator, make_simulator, output_map, simulate
from tests.conftest import PROBLEMS

needs_cc = pytest.mark.skipif(find_compiler() is None, reason="no C compiler found")
SHORT = ("simulation.t_final=0.9", "simulation.n_output=181")


@pytest.fixture(scope="module")
def short():
    problem = load_problem(PROBLEMS / "paper_4deg.yaml", SHORT)
    return problem, build_model(problem)


@needs_cc
def test_compiled_output_map_is_the_vm_to_the_last_bit(short):
    problem, model = short
    sim_c = problem.simulation.model_copy(update={"compiled": True})
    sim_vm = problem.simulation.model_copy(update={"compiled": False})
    traj = simulate(model, model.params.nominal(), sim_vm)
    args = (traj.t, traj.x.T, ca.DM(traj.p))
    y_c = np.array(output_map(model, sim_c)(*args))
    y_vm = np.array(output_map(model, sim_vm)(*args))
    assert output_map(model, sim_c).is_a("External") and not output_map(model, sim_vm).is_a(
        "External")
    np.testing.assert_array_equal(y_c, y_vm)
    np.testing.assert_array_equal(y_c.T, traj.y)


@needs_cc
@pytest.mark.parametrize("compiled", [True, False], ids=["compiled", "vm"])
def test_buffered_simulator_is_the_converting_path(short, compiled):
    problem, model = short
    sim = problem.simulation.model_copy(update={"compiled": compiled})
    simulator = make_simulator(model, sim)
    assert simulator.buffers is not None
    for k in range(2):  # the buffers are reused: a second p must not see the first
        p = model.params.nominal()
        p[model.params.index("strapons.windward.mass")] *= 1.0 + 0.1 * k
        a = simulator(p)
        b = _run(model, sim, simulator.integrator, simulator.outputs, p)
        np.testing.assert_array_equal(a.x, b.x)
        np.testing.assert_array_equal(a.y, b.y)
        np.testing.assert_array_equal(a.p, p)
    assert not a.x.flags.writeable and a.x.base is not simulator.buffers.X


@needs_cc
def test_integrator_failure_through_the_buffers(short):
    problem, model = short
    simulator = make_simulator(model, problem.simulation, IntegratorSettings(max_num_steps=5))
    with pytest.raises(IntegrationError, match="integrator cvodes failed"):
        simulator(model.params.nominal())


@needs_cc
def test_inlined_min_max_are_c99_fmin_fmax(tmp_path, monkeypatch):
    monkeypatch.setenv("SEPCASADI_CACHE", str(tmp_path / "cache"))
    x, y = ca.SX.sym("x"), ca.SX.sym("y")
    fun = ca.Function("mm", [x, y], [ca.vertcat(ca.fmin(x, y), ca.fmax(x, y))])
    (name, (text, opt)), = output_map_sources(fun).items()
    assert "fmin(x, y)" not in text and "fmax(x, y)" not in text
    lib, _ = cached_library(find_compiler(), "mm", {name: (text, opt)})
    ext = ca.external("mm", str(lib))
    values = [np.nan, -np.inf, -1.5, -0.0, 0.0, 2.0, np.inf]
    for a in values:
        for b in values:
            got, want = np.array(ext(a, b)).ravel(), np.array(fun(a, b)).ravel()
            np.testing.assert_array_equal(np.isnan(got), np.isnan(want))
            ok = ~np.isnan(want)
            np.testing.assert_array_equal(got[ok], want[ok])


def test_buffers_refuse_functions_of_another_grid(short):
    problem, model = short
    sim = problem.simulation.model_copy(update={"compiled": False})
    other = make_integrator(model, sim, np.linspace(0.0, 0.9, 91))
    with pytest.raises(ValueError, match="xf has 3510 entries, the output grid needs 7020"):
        simulate(model, model.params.nominal(), sim, other)


@needs_cc
def test_cache_key_holds_the_values_the_generators_only_name(monkeypatch):
    """Changing the optimisation or base flags or the text substitutions changes the key."""
    from sepcasadi.runtime import compiled

    keys: list[str] = []
    monkeypatch.setattr(compiled, "aliased_library", lambda stem, key, build: keys.append(key))

    def key() -> str:
        compiled._keyed_library("probe", "fingerprint", dict, (output_map_sources,))
        return keys[-1]

    base = key()
    assert key() == base
    monkeypatch.setattr(compiled, "LARGE_OPT", "-O0")
    assert key() != base
    monkeypatch.undo()
    monkeypatch.setattr(compiled, "aliased_library", lambda stem, key, build: keys.append(key))
    monkeypatch.setattr(compiled, "_INLINE_MIN_MAX", (("fmin(x, y)", "x"),))
    assert key() != base
    for name, value in (("FAST_OPT", "-O3"), ("BASE_FLAGS", ("-fPIC",))):
        monkeypatch.undo()
        monkeypatch.setattr(compiled, "aliased_library", lambda stem, key, build: keys.append(key))
        monkeypatch.setattr(compiled, name, value)
        assert key() != base, name


def test_library_key_holds_every_flag():
    """The sources' key changes with the flags of a source, native ones included."""
    from sepcasadi.runtime.compiler import Compiler, source_key
    from sepcasadi.runtime.simd import NATIVE_OPT, SCALAR_OPT

    cc = Compiler("cc", "/usr/bin/cc", "cc 1")
    keys = {source_key(cc, {"a.c": ("int x;", opt)}) for opt in (SCALAR_OPT, NATIVE_OPT, "-O1")}
    assert len(keys) == 3


def test_simulator_refuses_a_wrong_size_p_and_a_second_caller(short):
    """A scalar or short p would broadcast into every parameter; a run in progress is not shared."""
    problem, model = short
    simulator = make_simulator(model, problem.simulation.model_copy(update={"compiled": False}))
    for bad in (1.0, np.ones(3)):
        with pytest.raises(ValueError, match="parameters"):
            simulator(bad)
    simulator.buffers._lock.acquire()  # as if another thread were inside a run
    try:
        with pytest.raises(RuntimeError, match="two threads"):
            simulator(model.params.nominal())
    finally:
        simulator.buffers._lock.release()
    assert np.isfinite(simulator(model.params.nominal()).x).all()
