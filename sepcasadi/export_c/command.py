"""``sepcasadi codegen PROBLEM [--out DIR]``: write C, compile it, check it, say how well.

Steps: build the model; write the C folder (:mod:`sepcasadi.export_c.sources`);
run the problem's CVODES integration (the reference, and the source of the
contract's clearance keys); evaluate the fixed-step trajectory symbolically
and measure its error against CVODES. Then, if a C compiler is found
(``$CC``, else ``cc``): ``make`` the library and the example, load the
library back with :func:`casadi.external`, compare every function with its
symbolic original at random points and over the whole trajectory, and run the
example and compare what it prints with the Python result. A relative error
above 1e-12 in a pointwise function (right-hand side, outputs, Jacobians,
step), above 1e-9 in the trajectory, or an example that disagrees, is a
:class:`~sepcasadi.errors.NumericalFailure` (exit 1, nothing written).
Without a compiler the sources are written and the summary says they were not
checked (``checked: false``, ``check_message``, a warning).
"""

from __future__ import annotations

import math
import time
from pathlib import Path
from typing import Any

import numpy as np

from sepcasadi import names
from sepcasadi.errors import CompileError, ExampleError, NumericalFailure
from sepcasadi.export_c.example import run_example
from sepcasadi.export_c.fixed_step import fixed_step
from sepcasadi.export_c.functions import ExportedFunctions, exported_functions
from sepcasadi.export_c.header import check_names
from sepcasadi.export_c.sources import write_sources
from sepcasadi.export_c.templates import LIBRARY
from sepcasadi.export_c.verify import (
    Comparison,
    compare_library,
    compare_trajectory,
    fixed_step_error,
)
from sepcasadi.model.build import build_model
from sepcasadi.model.model import Model
from sepcasadi.problem.schema import Problem
from sepcasadi.runtime.compiler import (
    Compiler,
    find_compiler,
    requested_compiler,
    run_make,
)
from sepcasadi.runtime.hazard import hazard_metric
from sepcasadi.runtime.metrics import beta_validity_warnings, clearance_summary
from sepcasadi.runtime.simulate import Trajectory, simulate
from sepcasadi.version import __version__

EXAMPLE_TOL = 1e-12  # example program vs the symbolic trajectory, absolute [m], [s]


def run_cli(problem: Problem, args: Any, folder: Path) -> dict[str, Any]:
    """``sepcasadi codegen``: write, compile and check into ``folder``; return the summary."""
    return generate(problem, Path(folder), find_compiler())


def generate(problem: Problem, folder: Path, compiler: Compiler | None,
             n_points: int = 20) -> dict[str, Any]:
    """Write the C folder for ``problem`` and check it with ``compiler`` (None: do not).

    Raises
    ------
    NumericalFailure
        The generated code does not compile, or disagrees with the symbolic model.
    """
    model = build_model(problem)
    p = model.params.nominal()
    ex = exported_functions(model, fixed_step(problem.simulation))
    check_names(model, ex)  # bad names are bad input, before any file is written
    opts = write_sources(folder, model, ex, p, problem.name, __version__)
    reference = simulate(model, p, problem.simulation)
    symbolic = ex["trajectory"](p)
    summary = verification_summary(reference)
    summary["fixed_step"] = fixed_step_error(ex, symbolic, reference)
    summary["fixed_step_trajectory"] = _trajectory_bodies(ex, symbolic)
    summary["optimisation"] = opts
    if compiler is None:
        message = (f"no C compiler found (looked for {requested_compiler()!r}: $CC, else cc): "
                   "sources written but not compiled or checked")
        summary.update(checked=False, check_message=message, compiler=None, compile_s=None,
                       max_abs_error=None, max_rel_error=None, checks={}, example=None)
        summary["warnings"].append(message)
    else:
        summary.update(compile_and_check(folder, model, ex, p, reference, symbolic, compiler,
                                          n_points))
    summary["files"] = sorted(f.name for f in folder.iterdir())
    return summary


def verification_summary(reference: Trajectory) -> dict[str, Any]:
    """The one verdict of the verification run (CVODES at the nominal), as every command's.

    The headline keys are the hazard metric's (``collision``, ``verdict``,
    ``min_clearance_m``, ``bodies``, ``contacts``, ``definitions``); the
    whole-run minima stand beside them under names that say so.
    """
    hazard, whole = hazard_metric(reference), clearance_summary(reference)
    head = hazard.as_summary()
    for name, body in head["bodies"].items():
        body["whole_run_min_clearance_m"] = whole["bodies"][name]["min_clearance_m"]
    return {**head, "whole_run_min_clearance_m": whole["min_clearance_m"],
            "strapon_pairs_min_clearance_m": dict(whole["strapon_pairs_min_clearance_m"]),
            "warnings": [*hazard.warnings, *beta_validity_warnings(reference, {
                n: math.degrees(v) for n, v in reference.model.rules.beta_max})]}


def _trajectory_bodies(ex: ExportedFunctions, result: Any) -> dict[str, Any]:
    c_min = np.asarray(result[3], dtype=float).ravel()
    t_min = np.asarray(result[4], dtype=float).ravel()
    return {_clearance_key(n): {"min_clearance_m": float(c_min[i]),
                                "t_min_clearance_s": float(t_min[i])}
            for i, n in enumerate(ex.clearance_names)}


def _clearance_key(name: str) -> str:
    """Summary key of a clearance output: the strap-on for its core clearance, else the name."""
    parsed = names.parse(name)
    return parsed.body if parsed.other == names.CORE else name


def compile_and_check(folder: Path, model: Model, ex: ExportedFunctions, p: np.ndarray,
                      reference: Trajectory, symbolic: Any, compiler: Compiler,
                      n_points: int = 20) -> dict[str, Any]:
    """``make`` the folder, then check the library and the example against the symbolic model.

    Parameters
    ----------
    folder
        A folder written by :func:`~sepcasadi.export_c.sources.write_sources`.
    model, ex, p
        The model, its exported Functions and the parameter vector of the example.
    reference
        CVODES run at ``p`` (its states seed the random sample points).
    symbolic
        ``ex["trajectory"](p)`` evaluated symbolically.
    compiler
        The compiler.
    n_points
        Random points per pointwise Function.

    Returns
    -------
    dict
        Summary entries: checked, check_message, compiler, compile_s,
        max_abs_error, max_rel_error, checks, example.

    Raises
    ------
    NumericalFailure
        Compiling failed, a comparison exceeds its tolerance, or the example
        disagrees.
    """
    start = time.perf_counter()
    try:
        run_make(folder, compiler)
    except CompileError as exc:
        raise NumericalFailure(f"the generated C did not compile: {exc}") from None
    compile_s = time.perf_counter() - start
    library = str((folder / LIBRARY).resolve())
    comparisons = compare_library(library, ex, model, reference.x, n_points)
    comparisons.append(compare_trajectory(library, ex, [p], [symbolic]))
    bad = [c for c in comparisons if not c.ok]
    if bad:
        worst = max(bad, key=lambda c: c.max_rel_error / c.tolerance)
        raise NumericalFailure(
            f"compiled {worst.name} differs from the symbolic Function: max relative error "
            f"{worst.max_rel_error:.3g} > {worst.tolerance:g} (abs {worst.max_abs_error:.3g})")
    example = _check_example(folder, model, ex, symbolic)
    return {
        "checked": True,
        "check_message": _message(comparisons),
        "compiler": {"name": compiler.name, "path": compiler.path, "version": compiler.version},
        "compile_s": compile_s,
        "max_abs_error": max(c.max_abs_error for c in comparisons),
        "max_rel_error": max(c.max_rel_error for c in comparisons),
        "checks": {c.name: c.as_dict() for c in comparisons},
        "example": example,
    }


def _message(comparisons: list[Comparison]) -> str:
    n = sum(c.points for c in comparisons)
    worst = max(c.max_rel_error for c in comparisons)
    return (f"compiled code agrees with the symbolic Functions at {n} evaluations "
            f"(max relative error {worst:.3g}); example output agrees")


def _check_example(folder: Path, model: Model, ex: ExportedFunctions,
                   symbolic: Any) -> dict[str, Any]:
    try:
        printed = run_example(folder)
    except (ExampleError, OSError) as exc:
        raise NumericalFailure(f"the compiled example failed: {exc}") from None
    c_min = np.asarray(symbolic[3], dtype=float).ravel()
    t_min = np.asarray(symbolic[4], dtype=float).ravel()
    y_final = np.asarray(symbolic[2], dtype=float)[:, -1]
    diff = 0.0
    for i, name in enumerate(ex.clearance_names):
        if name not in printed:
            raise NumericalFailure(f"the compiled example printed no line for {name}")
        got = printed[name]
        final = y_final[model.output_table.index(name)]
        diff = max(diff, abs(got.min_m - c_min[i]), abs(got.t_min_s - t_min[i]),
                   abs(got.final_m - final))
    if diff > EXAMPLE_TOL:
        raise NumericalFailure(f"the compiled example prints clearances {diff:.3g} away from "
                               "the symbolic fixed-step trajectory")
    return {
        "clearance": {n: {"min_m": v.min_m, "t_min_s": v.t_min_s, "final_m": v.final_m}
                      for n, v in printed.items()},
        "max_abs_diff_vs_python": diff,
    }

