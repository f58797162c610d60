"""The documenting header and the parameter files, generated from the model's tables.

``sepcasadi_model.h`` documents every input and output of every exported
function (order, name, unit, frame), with an index macro per state, output and
parameter, and declares the convenience API of ``sepcasadi_api.c``.
``sepcasadi_params.c`` holds the name, unit and problem value of each entry
of ``p`` as array initialisers; ``params.txt`` holds the same as ``name value``
lines that the example program (or :func:`read_param_file`) reads back.

Every name, unit and note reaches the C text through
:mod:`sepcasadi.export_c.ctext` (identifiers checked valid and distinct,
comments and string literals escaped); :func:`check_names` runs before any
file is written.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from sepcasadi import names
from sepcasadi.errors import ProblemError
from sepcasadi.export_c.ctext import c_comment, c_string, identifiers
from sepcasadi.export_c.functions import PREFIX, ExportedFunctions
from sepcasadi.model.model import Model
from sepcasadi.model.rigid_body import N_STATE

_FRAMES = {
    "L": "L (local inertial)",
    "B": "own body axes",
    "C": "core axes",
    "S": "strap-on axes",
}

# Output quantity (names.parse(name).quantity) prefix -> what it is and the frame
# its components are in.
_OUTPUT_MEANING: tuple[tuple[str, str, str], ...] = (
    ("spring_force", "total separation-spring force on the strap-on (magnitude)", "-"),
    ("beta", "incidence of the strap-on in its separation plane, atan2(u_S.e_out, u_S.x_S) "
     "(+ when the cross-flow blows it towards the core)", "strap-on axes"),
    ("C_S", "side-force coefficient (+ away from the core)", "strap-on axes"),
    ("C_YM", "yawing-moment coefficient (+ nose opening)", "strap-on axes"),
    ("C_A", "axial-force coefficient", "strap-on axes"),
    ("clearance_parts", "features achieving the clearance to the core (clearance_parts) or "
     "to the strap-on named after it (clearance_parts_<name>): 8 * this strap-on's + the "
     "other body's (0 aft face, 1 aft rim, 2 aft frustum, 3 base corner, 4 cylinder, 5 shoulder, "
     "6 nose cone, 7 nose tip)", "-"),
    ("clearance_plume", "clearance to the core's plume keep-out cone (< 0: inside it)", "-"),
    ("clearance", "surface clearance (< 0: overlap, a collision)", "-"),
    ("spring_stroke_left", "largest compression - extension of the strap-on's springs "
     "(> 0 while any is within its stroke)", "-"),
    ("clear_margin", "nose tip aft of the core's aft face beyond analysis.clear_distance "
     "(> 0: clear of the core)", "core axes"),
    ("gap_opened", "lateral gap opened by the strap-on CG since t = 0", "core axes"),
    ("fall_aft", "aft fall of the strap-on CG since t = 0", "core axes"),
    ("gap_", "lateral surface gap at the station (cg, fwd shoulder, aft end)", "core axes"),
    ("trace_", "trace of a strap-on point relative to the core CG (x axial, r outward)",
     "core axes"),
    ("phi", "3-2-1 Euler angle (roll) of the body axes relative to L, output only",
     "L (local inertial)"),
    ("theta", "3-2-1 Euler angle (pitch) of the body axes relative to L, output only",
     "L (local inertial)"),
    ("psi", "3-2-1 Euler angle (yaw) of the body axes relative to L, output only",
     "L (local inertial)"),
    ("opening_angle", "angle of the strap-on axis from the core axis, outward +", "core axes"),
    ("kinetic_energy", "kinetic energy of all bodies", "-"),
    ("momentum_", "linear momentum of all bodies", "L (local inertial)"),
    ("angular_momentum_", "angular momentum of all bodies about the L origin",
     "L (local inertial)"),
)

_QUAT = "attitude quaternion of the body axes relative to L, {} (norm held at 1)"
_STATE_MEANING = {
    "x_L": "CG position", "y_L": "CG position", "z_L": "CG position",
    "u_B": "CG velocity relative to L", "v_B": "CG velocity relative to L",
    "w_B": "CG velocity relative to L",
    "q0_BL": _QUAT.format("scalar part"), "q1_BL": _QUAT.format("x part"),
    "q2_BL": _QUAT.format("y part"), "q3_BL": _QUAT.format("z part"),
    "p_B": "body rate", "q_B": "body rate", "r_B": "body rate",
}


def macro(name: str) -> str:
    """C identifier of an entry name: ``strapons.a.springs.0.stiffness`` ->
    ``STRAPONS__A__SPRINGS__0__STIFFNESS`` (ProblemError if it cannot be one)."""
    return identifiers([name], "entry")[0]


def check_names(model: Model, ex: ExportedFunctions) -> None:
    """ProblemError unless every table's names give valid, distinct C identifiers."""
    identifiers(model.states.names, "state")
    identifiers(model.output_table.names, "output")
    identifiers(ex.clearance_names, "clearance")
    identifiers(model.params.names, "parameter")


def frame_of(name: str) -> str:
    """Frame of a named quantity from its suffix (``_L``, ``_B``, ``_C``, ``_S``)."""
    base = name.split("[")[0].rsplit(".", 1)[-1]
    suffix = base.rsplit("_", 1)[-1] if "_" in base else ""
    return _FRAMES.get(suffix, "-")


def output_meaning(name: str) -> tuple[str, str]:
    """(meaning, frame) of an output by its name."""
    quantity = names.parse(name).quantity
    for prefix, meaning, frame in _OUTPUT_MEANING:
        if quantity.startswith(prefix):
            return meaning, frame
    return "", frame_of(name)


def _state_note(model: Model, name: str) -> str:
    parsed = names.parse(name)
    body, quantity = parsed.body, parsed.quantity
    note = _STATE_MEANING.get(quantity, "")
    if quantity.endswith("_L"):
        return f"{note}, frame L"
    if quantity.endswith("_B"):
        axes = "C (core axes)" if body == model.core_name else f"S (axes of strap-on {body})"
        return f"{note}, frame {axes}"
    return note


def _table_block(title: str, tag: str, names: Sequence[str], units: Sequence[str],
                 notes: Sequence[str]) -> list[str]:
    lines = [f"/* ---- {c_comment(title)} ---- */"]
    macros = identifiers(names, tag.lower())
    width = max(len(m) for m in macros) + len(tag) + 12
    for i, (n, m, u, note) in enumerate(zip(names, macros, units, notes, strict=True)):
        lines.append(f"#define {f'SEPCASADI_{tag}_{m}':<{width}} {i:>4}"
                     f"  /* {c_comment(f'{n} [{u}] {note}')} */")
    return lines


def _function_docs(ex: ExportedFunctions, model: Model) -> list[str]:
    nx, n_p, ny = len(model.states), len(model.params), len(model.output_table)
    s = ex.scheme
    nc = len(ex.clearance_names)
    return [
        " * Functions (CasADi calling convention: fname(arg, res, iw, w, mem), work sizes",
        " * from fname_work(); declared in gen_<short>.h; the wrappers below hide this):",
        " *",
        f" *   {PREFIX}f          (t [s], x[{nx}], p[{n_p}]) -> xdot[{nx}]   dx/dt [unit of x / s]",
        f" *   {PREFIX}outputs    (t [s], x[{nx}], p[{n_p}]) -> y[{ny}]",
        f" *   {PREFIX}x0         (p[{n_p}]) -> x0[{nx}]   paper Eqs. (4), (8)",
        f" *   {PREFIX}jac_f_x    (t, x, p) -> dfdx[{nx}x{nx}]   dense, column-major:",
        " *                        dfdx[i + NX*j] = d xdot_i / d x_j",
        f" *   {PREFIX}jac_f_p    (t, x, p) -> dfdp[{nx}x{n_p}]  dense, column-major:",
        " *                        dfdp[i + NX*j] = d xdot_i / d p_j",
        f" *   {PREFIX}step       (t [s], x[{nx}], p[{n_p}], h [s]) -> x_next[{nx}]",
        " *                        one classical RK4 step of size h from t",
        f" *   {PREFIX}trajectory (p[{n_p}]) -> t[{s.n_output}] [s], x[{nx}x{s.n_output}],",
        f" *                        y[{ny}x{s.n_output}] (column k = output time k),",
        f" *                        clearance_min[{nc}] [m], clearance_t_min[{nc}] [s]",
        f" *                        RK4 from x0(p), {s.substeps} steps of h = {s.h:.6g} s per",
        f" *                        output interval of {s.dt_output:.6g} s ({s.n_steps} steps",
        f" *                        to t = {s.t_final:g} s); minimum over the output times",
        " *                        of each clearance output (order: SEPCASADI_CLEARANCE_*)",
        " *                        and the time it is first attained.",
        " *",
        " * Step size: h must resolve the softplus end of spring stroke (width",
        " * simulation.contact_smoothing); h = min(1e-4 s, width / (1 m/s)), rounded to",
        " * divide the output interval. Its error against CVODES is measured by",
        " * `sepcasadi codegen` and written to summary.json (fixed_step).",
    ]


_DECLARATIONS = (
    "/* ---- tables (sepcasadi_params.c) ---- */",
    "extern const char *const sepcasadi_state_names[SEPCASADI_NX];",
    "extern const char *const sepcasadi_state_units[SEPCASADI_NX];",
    "extern const char *const sepcasadi_output_names[SEPCASADI_NY];",
    "extern const char *const sepcasadi_output_units[SEPCASADI_NY];",
    "extern const char *const sepcasadi_param_names[SEPCASADI_NP];",
    "extern const char *const sepcasadi_param_units[SEPCASADI_NP];",
    "extern const char *const sepcasadi_clearance_names[SEPCASADI_NC];",
    "extern const double sepcasadi_p_nominal[SEPCASADI_NP];  /* the problem's values */",
    "",
    "/* ---- convenience API (sepcasadi_api.c); return 0 on success; thread safe.",
    " * sepcasadi_rhs and sepcasadi_rk4_step copy x first: xdot / x_next may be x. */",
    "int sepcasadi_rhs(double t, const double *x, const double *p, double *xdot);",
    "int sepcasadi_eval_outputs(double t, const double *x, const double *p, double *y);",
    "int sepcasadi_initial_state(const double *p, double *x0);",
    "int sepcasadi_rhs_jac_x(double t, const double *x, const double *p, double *dfdx);",
    "int sepcasadi_rhs_jac_p(double t, const double *x, const double *p, double *dfdp);",
    "int sepcasadi_rk4_step(double t, const double *x, const double *p, double h,",
    "                       double *x_next);",
    "/* Any output pointer may be NULL. t[N_OUTPUT], x[NX*N_OUTPUT], y[NY*N_OUTPUT],",
    " * clearance_min[NC], clearance_t_min[NC]. Allocates its work space with malloc. */",
    "int sepcasadi_run_trajectory(const double *p, double *t, double *x, double *y,",
    "                             double *clearance_min, double *clearance_t_min);",
    "/* Overrides entries of p from a file of `name value` lines ('#' comments);",
    " * returns 0, -1 if the file cannot be read, or the 1-based line of a bad entry. */",
    "int sepcasadi_read_params(const char *path, double *p);",
    "",
    "#ifdef __cplusplus",
    "}",
    "#endif",
    "#endif /* SEPCASADI_MODEL_H */",
    "",
)


def _preamble(model: Model, problem_name: str, version: str) -> list[str]:
    """The opening comment: what the model is, its frames and its state layout."""
    return [
        f"/* sepcasadi_model.h -- generated by sepcasadi {c_comment(version)} for problem "
        f"{c_comment(repr(problem_name))}.",
        " *",
        " * Strap-on separation model: core + strap-ons as 6-DOF rigid bodies, springs, thrust,",
        " * aerodynamics, clearance. Self-contained C99 (no Python, no CasADi at run time).",
        " * Units SI throughout (angles in rad). Frames: L local inertial (parallel to the",
        " * body frames at separation, moving uniformly with the vehicle); each body's own",
        " * axes B (C for the core, S for a strap-on). All arrays are double; matrices",
        " * dense, column-major.",
        " *",
        f" * Bodies in state order: {', '.join(model.body_names)}; {N_STATE} states each:",
        " *   x_L y_L z_L [m] CG position in L; u_B v_B w_B [m/s] CG velocity, body axes;",
        " *   q0_BL q1_BL q2_BL q3_BL [-] attitude quaternion of B relative to L (scalar",
        " *   first: B is L turned by a about the unit axis n for (cos a/2, n sin a/2);",
        " *   C_BL = R(q/|q|)^T; x0 = (1, 0, 0, 0), Eq. (8)); p_B q_B r_B [rad/s] body rates.",
        " *   The 3-2-1 Euler angles phi theta psi are outputs (<body>.theta, ...), not states.",
        " *",
    ]


def model_header(model: Model, ex: ExportedFunctions, problem_name: str,
                 version: str) -> str:
    """Text of ``sepcasadi_model.h``."""
    s = ex.scheme
    states = model.states
    state_notes = [_state_note(model, n) for n in states.names]
    out_notes = []
    for n in model.output_table.names:
        meaning, frame = output_meaning(n)
        out_notes.append(f"{meaning}; frame {frame}")
    par_notes = [f"frame {frame_of(n)}" for n in model.params.names]
    lines = [
        *_preamble(model, problem_name, version),
        *_function_docs(ex, model),
        " */",
        "#ifndef SEPCASADI_MODEL_H",
        "#define SEPCASADI_MODEL_H",
        "",
        *[f'#include "gen_{name.removeprefix(PREFIX)}.h"' for name in ex.functions],
        "",
        "#ifdef __cplusplus",
        'extern "C" {',
        "#endif",
        "",
        f"#define SEPCASADI_NX {len(states)}",
        f"#define SEPCASADI_NP {len(model.params)}",
        f"#define SEPCASADI_NY {len(model.output_table)}",
        f"#define SEPCASADI_N_STRAPON {len(model.strapon_names)}",
        f"#define SEPCASADI_NC {len(ex.clearance_names)}  /* clearances the trajectory reports */",
        f"#define SEPCASADI_N_OUTPUT {s.n_output}  /* output times of the trajectory */",
        f"#define SEPCASADI_T_FINAL_S {s.t_final!r}",
        f"#define SEPCASADI_DT_OUTPUT_S {s.dt_output!r}",
        f"#define SEPCASADI_STEP_S {s.h!r}  /* RK4 step of the trajectory */",
        f"#define SEPCASADI_SUBSTEPS {s.substeps}  /* RK4 steps per output interval */",
        "",
        *_table_block(f"states x[{len(states)}]", "X", states.names, states.units, state_notes),
        "",
        *_table_block(f"outputs y[{len(model.output_table)}]", "Y", model.output_table.names,
                      model.output_table.units, out_notes),
        "",
        *_table_block("trajectory clearance_min / clearance_t_min", "CLEARANCE",
                      ex.clearance_names, ["m"] * len(ex.clearance_names),
                      ["minimum over the output times"] * len(ex.clearance_names)),
        "",
        *_table_block(f"parameters p[{len(model.params)}] (problem-file paths)", "P",
                      model.params.names, model.params.units, par_notes),
        "",
        *_DECLARATIONS,
    ]
    return "\n".join(lines)


def _string_array(name: str, size: str, items: Sequence[str]) -> list[str]:
    return [f"const char *const {name}[{size}] = {{",
            *[f"    {c_string(v)}," for v in items], "};"]


def params_source(model: Model, ex: ExportedFunctions, p: np.ndarray) -> str:
    """Text of ``sepcasadi_params.c``: name/unit tables and the problem's ``p``."""
    bad = [n for n, v in zip(model.params.names, p, strict=True) if not np.isfinite(v)]
    if bad:
        raise ProblemError(f"codegen: parameter {c_comment(bad[0])} is not finite")
    lines = [
        "/* sepcasadi_params.c -- generated by sepcasadi: tables and the problem's p. */",
        '#include "sepcasadi_model.h"',
        "",
        *_string_array("sepcasadi_state_names", "SEPCASADI_NX", model.states.names),
        *_string_array("sepcasadi_state_units", "SEPCASADI_NX", model.states.units),
        *_string_array("sepcasadi_output_names", "SEPCASADI_NY", model.output_table.names),
        *_string_array("sepcasadi_output_units", "SEPCASADI_NY", model.output_table.units),
        *_string_array("sepcasadi_param_names", "SEPCASADI_NP", model.params.names),
        *_string_array("sepcasadi_param_units", "SEPCASADI_NP", model.params.units),
        *_string_array("sepcasadi_clearance_names", "SEPCASADI_NC", ex.clearance_names),
        "",
        "const double sepcasadi_p_nominal[SEPCASADI_NP] = {",
        *[f"    {float(v)!r},  /* {c_comment(f'{i}: {n} [{u}]')} */"
          for i, (n, u, v) in enumerate(zip(model.params.names, model.params.units, p,
                                            strict=True))],
        "};",
        "",
    ]
    return "\n".join(lines)


def param_file_text(model: Model, p: np.ndarray) -> str:
    """Text of ``params.txt``: one ``name value`` line per entry of ``p`` (unit as comment)."""
    lines = ["# sepcasadi parameters: name value  # [unit]; values are exact (repr)"]
    width = max(len(n) for n in model.params.names)
    for n, u, v in zip(model.params.names, model.params.units, p, strict=True):
        lines.append(f"{n:<{width}} {float(v)!r}  # [{u}]")
    return "\n".join(lines) + "\n"


def read_param_file(path: Path, model: Model, base: np.ndarray | None = None) -> np.ndarray:
    """Parameter vector from a ``params.txt`` (entries not listed keep ``base``)."""
    p = model.params.nominal() if base is None else np.array(base, dtype=float)
    for line in Path(path).read_text().splitlines():
        text = line.split("#", 1)[0].split()
        if text:
            p[model.params.index(text[0])] = float(text[1])
    return p
