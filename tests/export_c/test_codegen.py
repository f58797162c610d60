"""Generated C: equal to the symbolic model, the example builds and agrees, the cache works.

The default tests use the paper's problem shortened to 0.3 s with 5
clearance stations (same right-hand side, smaller outputs function, faster
reference runs); ``--runslow`` adds the full problem through the command line
with a from-scratch ``make``. Tests that compile skip when no C compiler is
found ($CC, else cc).
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess

import casadi as ca
import numpy as np
import pytest

import sepcasadi.runtime.compiler as compiler_mod
from sepcasadi import names
from sepcasadi.cli import main
from sepcasadi.errors import NumericalFailure
from sepcasadi.export_c.command import compile_and_check, generate
from sepcasadi.export_c.example import parse_example_output, run_example
from sepcasadi.export_c.fixed_step import fixed_step, step_target
from sepcasadi.export_c.functions import exported_functions
from sepcasadi.export_c.header import param_file_text, read_param_file
from sepcasadi.export_c.templates import EXAMPLE, LIBRARY
from sepcasadi.export_c.verify import errors, sample_points
from sepcasadi.model.build import build_model
from sepcasadi.problem.loader import load_problem
from sepcasadi.problem.schema import Problem
from sepcasadi.runtime.compiler import find_compiler, run_make
from sepcasadi.runtime.output_names import core_clearances
from sepcasadi.runtime.simulate import make_integrator, output_grid, simulate
from tests.conftest import PROBLEMS

PAPER = PROBLEMS / "paper_4deg.yaml"
SHORT = ("simulation.t_final=0.3", "simulation.n_output=61",
         "simulation.clearance_stations=5", "analysis.window=null")
STIFFNESS = "strapons.windward.springs.0.stiffness"

needs_cc = pytest.mark.skipif(find_compiler() is None,
                              reason="no C compiler found ($CC, else cc): cannot compile")


def _short(*extra: str) -> Problem:
    return load_problem(PAPER, [*SHORT, *extra])


@pytest.fixture(scope="module")
def built(tmp_path_factory: pytest.TempPathFactory) -> dict:
    """``sepcasadi codegen`` of the short problem, through the command line."""
    if find_compiler() is None:
        pytest.skip("no C compiler found ($CC, else cc): cannot compile")
    out = tmp_path_factory.mktemp("codegen") / "c"
    args = ["codegen", str(PAPER), "--out", str(out)]
    for s in SHORT:
        args += ["--set", s]
    assert main(args) == 0
    problem = _short()
    model = build_model(problem)
    ex = exported_functions(model, fixed_step(problem.simulation))
    return {"out": out, "summary": json.loads((out / "summary.json").read_text()),
            "problem": problem, "model": model, "ex": ex}


# -- no compiler needed ---------------------------------------------------------------------


def test_step_resolves_contact_and_divides_output_interval():
    problem = load_problem(PAPER)
    s = fixed_step(problem.simulation)
    assert s.h <= step_target(problem.simulation.contact_smoothing) * (1 + 1e-12)
    assert s.substeps * s.h == pytest.approx(s.dt_output, rel=1e-14)
    assert s.h == pytest.approx(1e-4)  # 0.1 mm smoothing: h = 1e-4 s, 50 steps per 5 ms
    wide = problem.simulation.model_copy(update={"contact_smoothing": 1e-5})
    assert fixed_step(wide).h <= 1e-5 * (1 + 1e-12)


def test_relative_error_measure():
    s = np.array([[1.0, 1.0, 1e-3], [2.0, 1e-15, -1e-3]])
    assert errors(s, s) == (0.0, 0.0)
    c = s.copy()
    c[0, 0] *= 1 + 1e-10
    assert errors(c, s)[1] == pytest.approx(1e-10, rel=1e-3)
    c = s.copy()
    c[1, 1] += 1e-16  # near a zero crossing: relative to 1e-8 of the entry's scale
    assert errors(c, s) == pytest.approx((1e-16, 1e-8), rel=1e-3)
    c = s.copy()
    c[0, 2] = np.nan
    assert errors(c, s)[0] == np.inf


def test_without_compiler_sources_are_written_unchecked(tmp_path, monkeypatch):
    monkeypatch.setenv("CC", str(tmp_path / "missing" / "cc"))
    out = tmp_path / "c"
    args = ["codegen", str(PAPER), "--out", str(out)]
    for s in SHORT:
        args += ["--set", s]
    assert main(args) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["checked"] is False
    assert "not compiled or checked" in summary["check_message"]
    assert summary["max_rel_error"] is None and summary["warnings"]
    for key in ("collision", "min_clearance_m", "bodies", "files", "max_abs_error"):
        assert key in summary
    for name in ("gen_f.c", "gen_trajectory.c", "sepcasadi_model.h", "sepcasadi_params.c",
                 "params.txt", "main.c", "Makefile"):
        assert (out / name).is_file() and name in summary["files"]
    assert not (out / LIBRARY).exists()


def test_header_documents_every_entry_in_order(tmp_path):
    problem = _short()
    model = build_model(problem)
    out = tmp_path / "c"
    out.mkdir()
    generate(problem, out, compiler=None)
    header = (out / "sepcasadi_model.h").read_text()
    for tag, table in (("X", model.states), ("Y", model.output_table), ("P", model.params)):
        found = re.findall(rf"#define SEPCASADI_{tag}_\w+\s+(\d+)\s+/\* (\S+) \[([^\]]*)\]",
                           header)
        assert [int(i) for i, _, _ in found] == list(range(len(table)))
        assert tuple(n for _, n, _ in found) == table.names
        assert tuple(u for _, _, u in found) == table.units
    assert f"#define SEPCASADI_STEP_S {fixed_step(problem.simulation).h!r}" in header
    p = read_param_file(out / "params.txt", model)
    assert np.array_equal(p, model.params.nominal())
    # macros are names.c_identifier of the names: one-to-one, "." -> "__", [i,j] -> __i__j
    assert re.search(r"#define SEPCASADI_P_STRAPONS__WINDWARD__SPRINGS__0__STIFFNESS\s+\d+",
                     header)
    assert re.search(r"#define SEPCASADI_P_CORE__INERTIA_B__0__1\s+\d+", header)
    macros = re.findall(r"#define (SEPCASADI_\w+)", header)
    assert len(macros) == len(set(macros))


def test_header_escapes_a_hostile_problem_name(tmp_path):
    """Past the schema (which refuses it), the header still cannot be broken by a name."""
    hostile = 'x */ __attribute__((constructor)) static void p(void) { system("id"); } /* ??/'
    headers = []
    for name in ("benign", hostile):
        out = tmp_path / name[:1]
        out.mkdir()
        generate(_short().model_copy(update={"name": name}), out, compiler=None)
        headers.append((out / "sepcasadi_model.h").read_text())
    benign, bad = headers
    assert bad.count("*/") == benign.count("*/") and "??/" not in bad
    first_comment = bad[: bad.index("*/")]
    assert "__attribute__((constructor))" in first_comment  # kept as text, inside it
    cc = find_compiler()
    if cc is not None:
        subprocess.run([cc.path, "-std=c99", "-trigraphs", "-fsyntax-only", "-x", "c",
                        str(tmp_path / "x" / "sepcasadi_model.h")], check=True)


def test_generated_functions_hold_no_data_strings(tmp_path):
    """CasADi's generated C never quotes a name: only the header and tables hold them."""
    problem = _short()
    out = tmp_path / "c"
    out.mkdir()
    generate(problem, out, compiler=None)
    for path in out.glob("gen_*"):
        text = path.read_text()
        assert "windward" not in text and "leeward" not in text and problem.name not in text


# -- compiled -------------------------------------------------------------------------------


@needs_cc
def test_command_summary_contract(built):
    s = built["summary"]
    for key in ("command", "problem", "version", "elapsed_s", "collision", "min_clearance_m",
                "bodies", "max_abs_error", "max_rel_error", "files"):
        assert key in s
    assert s["checked"] is True and s["max_rel_error"] <= 1e-12
    assert set(s["bodies"]) == {"leeward", "windward"}
    assert {LIBRARY, EXAMPLE, "sepcasadi_model.h"} <= set(s["files"])
    assert s["fixed_step"]["max_abs_clearance_error_m"] < 1e-6  # vs CVODES


@needs_cc
def test_compiled_functions_equal_symbolic(built):
    model, ex = built["model"], built["ex"]
    library = str(built["out"] / LIBRARY)
    x_ref = simulate(model, model.params.nominal(), built["problem"].simulation).x
    points = sample_points(model, x_ref, ex.scheme.t_final, 12, np.random.default_rng(7))
    for short in ("f", "outputs", "jac_f_x", "jac_f_p", "step"):
        fn = ex[short]
        compiled = ca.external(fn.name(), library)
        for t, x, p in points:
            args = (t, x, p, ex.scheme.h) if short == "step" else (t, x, p)
            c, s = np.array(compiled(*args)), np.array(fn(*args))
            assert c.shape == s.shape
            e_abs, e_rel = errors(c.ravel()[None], s.ravel()[None])
            assert e_rel <= 1e-12, (short, e_abs, e_rel)


@needs_cc
def test_example_prints_python_fixed_step_result(built):
    model, ex = built["model"], built["ex"]
    printed = run_example(built["out"])
    t, _, y, c_min, t_min = (np.asarray(v, dtype=float) for v in
                             ex["trajectory"](model.params.nominal()))
    assert list(printed) == list(ex.clearance_names)
    for i, name in enumerate(ex.clearance_names):
        final = y[model.output_table.index(name), -1]
        assert printed[name].min_m == pytest.approx(c_min.ravel()[i], abs=1e-9)
        assert printed[name].t_min_s == pytest.approx(t_min.ravel()[i], abs=1e-9)
        assert printed[name].final_m == pytest.approx(final, abs=1e-9)


@needs_cc
def test_changed_parameter_file_changes_printed_result(built, tmp_path):
    """A --set on a spring stiffness, written as a parameter file, read by the example."""
    changed = _short(f"{STIFFNESS}=250000.0")
    model = build_model(changed)
    p = model.params.nominal()
    assert p[model.params.index(STIFFNESS)] == 250000.0
    path = tmp_path / "params.txt"
    path.write_text(param_file_text(model, p))
    printed = run_example(built["out"], path)
    nominal = run_example(built["out"])
    _, _, y, _, _ = (np.asarray(v, dtype=float) for v in built["ex"]["trajectory"](p))
    name = names.clearance("windward")
    final = y[model.output_table.index(name), -1]
    assert abs(printed[name].final_m - nominal[name].final_m) > 1e-3
    assert printed[name].final_m == pytest.approx(final, abs=1e-9)


API_PROGRAM = r"""
#include <stdio.h>
#include <string.h>
#include "sepcasadi_model.h"
int main(void) {
    double p[SEPCASADI_NP], x[SEPCASADI_NX], xdot[SEPCASADI_NX], t = 0.0;
    static double jac[SEPCASADI_NX * SEPCASADI_NX];
    int i, k;
    memcpy(p, sepcasadi_p_nominal, sizeof p);
    if (sepcasadi_initial_state(p, x)) return 1;
    for (k = 0; k < 200; ++k, t += SEPCASADI_STEP_S)
        if (sepcasadi_rk4_step(t, x, p, SEPCASADI_STEP_S, x)) return 1;  /* in place */
    if (sepcasadi_rhs(t, x, p, xdot) || sepcasadi_rhs_jac_x(t, x, p, jac)) return 1;
    for (i = 0; i < SEPCASADI_NX; ++i)
        printf("%.17g %.17g %.17g\n", x[i], xdot[i], jac[i + SEPCASADI_NX * 3]);
    return 0;
}
"""


@needs_cc
def test_c_api_wrappers_match_python(built, tmp_path):
    """Plain-C API: initial state, 200 RK4 steps in place, rhs, a Jacobian column."""
    folder = built["out"]
    src = tmp_path / "api.c"
    src.write_text(API_PROGRAM)
    exe = tmp_path / "api"
    subprocess.run([find_compiler().path, "-std=c99", "-O1", f"-I{folder}", str(src),
                    str(folder / "libsepcasadi_model.a"), "-lm", "-o", str(exe)], check=True)
    printed = np.loadtxt(subprocess.run([str(exe)], capture_output=True, text=True,
                                        check=True).stdout.splitlines())
    model, ex = built["model"], built["ex"]
    p = model.params.nominal()
    x, t = np.array(model.x0(p)).ravel(), 0.0
    for _ in range(200):
        x = np.array(ex["step"](t, x, p, ex.scheme.h)).ravel()
        t += ex.scheme.h
    xdot = np.array(ex["f"](t, x, p)).ravel()
    jac_col = np.array(ex["jac_f_x"](t, x, p))[:, 3]
    for got, want in zip(printed.T, (x, xdot, jac_col), strict=True):
        assert errors(got[None], want[None])[1] <= 1e-12, (got, want)


@needs_cc
def test_tampered_code_is_a_numerical_failure(built, tmp_path):
    folder = tmp_path / "tampered"
    shutil.copytree(built["out"], folder)
    source = folder / "gen_f.c"
    text = source.read_text()
    assert "res[0][0]=" in text
    source.write_text(text.replace("res[0][0]=", "res[0][0]=(1.+1e-9)*", 1))
    model, ex = built["model"], built["ex"]
    p = model.params.nominal()
    reference = simulate(model, p, built["problem"].simulation)
    with pytest.raises(NumericalFailure, match="sepcasadi_f differs"):
        compile_and_check(folder, model, ex, p, reference, ex["trajectory"](p), find_compiler(),
                          n_points=6)


def _clearances_through(model, sim, names, th):
    """Strap-on clearances on the grid through ``simulate``'s integrator, as MX of ``th``."""
    p = ca.MX(ca.DM(model.params.nominal()))
    for j, n in enumerate(names):
        p[model.params.index(n)] = th[j]
    grid = output_grid(sim)
    x0 = model.x0(p)
    X = ca.horzcat(x0, make_integrator(model, sim, grid)(x0=x0, p=p)["xf"])
    rows = [model.output_table.index(o) for o in core_clearances(model)]
    return model.outputs.map(len(grid))(ca.DM(grid).T, X, p)[rows, :]


@needs_cc
def test_compiled_integrator_matches_vm_and_is_cached(tmp_path, monkeypatch):
    monkeypatch.setenv("SEPCASADI_CACHE", str(tmp_path / "cache"))
    problem = _short()
    model = build_model(problem)
    compiled = problem.simulation.model_copy(update={"compiled": True})
    vm = simulate(model, model.params.nominal(), problem.simulation)
    cc = simulate(model, model.params.nominal(), compiled)
    assert np.abs(cc.x - vm.x).max() <= 1e-12 * np.abs(vm.x).max()
    # one DAE library, and one library of the outputs mapped over the grid (under its key
    # and its cheap alias)
    assert len(list((tmp_path / "cache").glob("dae-*.so"))) == 1
    assert len(list((tmp_path / "cache").glob("output_map*.so"))) == 2

    def no_compile(*args, **kwargs):
        raise AssertionError("compiled again despite the cache")

    monkeypatch.setattr(compiler_mod, "compile_shared", no_compile)
    names = [STIFFNESS, "strapons.windward.aero.multipliers.C_SF", "strapons.leeward.mass"]
    grads = []
    for sim in (problem.simulation, compiled):
        th = ca.MX.sym("th", len(names))
        C = _clearances_through(model, sim, names, th)  # (strap-ons, times): 122 outputs
        jac = ca.Function("fwd_sens", [th], [ca.jacobian(ca.vec(C), th)])  # forward mode
        grad = ca.Function("adj_sens", [th], [ca.gradient(C[1, -1], th)])  # adjoint mode
        theta = model.params.nominal()[[model.params.index(n) for n in names]]
        grads.append((np.array(jac(theta)), np.array(grad(theta)).ravel()))
    (j_vm, g_vm), (j_cc, g_cc) = grads
    assert np.abs(j_cc - j_vm).max() <= 1e-9 * np.abs(j_vm).max() and np.abs(j_vm).max() > 0
    assert np.allclose(g_cc, g_vm, rtol=1e-9, atol=0)
    assert np.allclose(g_vm, j_vm[-1], rtol=1e-3, atol=1e-9 * np.abs(j_vm[-1]).max())  # adj vs fwd


def test_compiled_without_compiler_is_an_integration_error(tmp_path, monkeypatch):
    from sepcasadi.errors import IntegrationError

    monkeypatch.setenv("CC", str(tmp_path / "missing" / "cc"))
    problem = _short("simulation.compiled=true")
    with pytest.raises(IntegrationError, match="C compiler"):
        make_integrator(build_model(problem), problem.simulation)


# -- slow -----------------------------------------------------------------------------------


@pytest.mark.slow
@needs_cc
def test_full_problem_from_scratch_and_set_stiffness(tmp_path):
    """The paper's problem: command, then ``make clean all`` by hand, then a --set rebuild."""
    out = tmp_path / "c"
    assert main(["codegen", str(PAPER), "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["checked"] and summary["max_rel_error"] <= 1e-12
    run_make(out, find_compiler(), ("clean",))
    assert not (out / EXAMPLE).exists()
    run_make(out, find_compiler())
    problem = load_problem(PAPER)
    model = build_model(problem)
    ex = exported_functions(model, fixed_step(problem.simulation))
    result = [np.asarray(v, dtype=float) for v in ex["trajectory"](model.params.nominal())]
    printed = run_example(out)
    for i, name in enumerate(ex.clearance_names):
        assert printed[name].min_m == pytest.approx(result[3].ravel()[i], abs=1e-9)
        final = result[2][model.output_table.index(name), -1]
        assert printed[name].final_m == pytest.approx(final, abs=1e-9)
    out2 = tmp_path / "c2"
    assert main(["codegen", str(PAPER), "--out", str(out2), "--set",
                 f"{STIFFNESS}=250000.0"]) == 0
    changed = run_example(out2)
    assert abs(changed[names.clearance("windward")].final_m
               - printed[names.clearance("windward")].final_m) > 1e-3
    text = (out2 / "params.txt").read_text()
    assert re.search(rf"^{re.escape(STIFFNESS)}\s+250000\.0\b", text, re.M)


def test_parse_example_output():
    text = ("sepcasadi example: RK4, h = 0.0001 s\n"
            "a.clearance.core: min 0.25 m at t = 0.5 s; final 3 m\n"
            "cpu time per trajectory: 1 s\n")
    parsed = parse_example_output(text)
    assert list(parsed) == [names.clearance("a")]
    got = parsed[names.clearance("a")]
    assert (got.min_m, got.t_min_s, got.final_m) == (0.25, 0.5, 3.0)

