"""Lane kernels: CasADi's scalar C of an SX Function rewritten to evaluate 8 samples at once.

CasADi emits scalar code (one sample per call) and its ``thread`` map does
not vectorise. :func:`lane_kernel` takes the body CasADi generates for an SX
Function (a straight list of assignments ``aNNN=...;``) and wraps it in
``#pragma omp simd`` loops over :data:`LANES` samples: input ``i`` entry
``j`` of lane ``s`` is ``arg[i][j*LANES+s]``, outputs likewise (no input may
overlap an output: they are ``restrict``). The body is
cut into loops of at most :data:`MAX_STATEMENTS` statements (gcc 12 gives up
on longer ones: measured on the clearances, 5 of 16 loops of 1,200
statements vectorised, 172 of 186 of 100, 4x faster); a work variable whose
value crosses a cut is an array over the lanes, loaded into and stored from
a scalar of each loop (gcc if-converts selections of scalars, not of array
elements). CasADi's ``&&``/``||`` become ``&``/``|`` of comparisons (no
branch, the same 0/1), and ``-fno-tree-sink`` stops gcc sinking operands
into the arms of a selection (which made branches again). The statements
and their operands are CasADi's, in CasADi's order, so each lane performs
the same IEEE operations as the scalar code (with ``-ffp-contract=off`` no
fused multiply-add; the C library's functions are called per lane unless
the compiler has a vector variant of the same function).

:func:`native_opt` try-compiles a small lane loop with :data:`NATIVE_OPT`
(``-O3 -march=native -fopenmp-simd -fno-math-errno -fno-tree-sink``) and returns it, or
:data:`SCALAR_OPT` (the pragma is then ignored: one lane after another) when
the compiler refuses a flag. ``-ffast-math`` is never used: it would let the
compiler reorder operations and call glibc's less accurate vector functions.
"""

from __future__ import annotations

import re
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path

import casadi as ca

from sepcasadi.errors import CompileError
from sepcasadi.runtime.compiled import inline_min_max
from sepcasadi.runtime.compiler import FAST_OPT, Compiler

LANES = 8
MAX_STATEMENTS = 100
NATIVE_OPT = "-O3 -march=native -fopenmp-simd -fno-math-errno -fno-tree-sink"
SCALAR_OPT = FAST_OPT
#: calls the compiler vectorises itself (the fmin/fmax helpers after
#: :func:`~sepcasadi.runtime.compiled.inline_min_max` are selections)
VECTOR_CALLS = frozenset({"sqrt", "fabs", "floor", "ceil", "casadi_sq", "casadi_fabs",
                          "casadi_fmin", "casadi_fmax", "casadi_sign"})
#: calls of the C library (or CasADi helpers calling it) made per lane through a
#: ``declare simd`` wrapper, by number of arguments
LANE_CALLS = {**dict.fromkeys(("exp", "log", "log1p", "expm1", "tanh", "sinh", "cosh", "sin",
                               "cos", "tan", "asin", "acos", "atan", "asinh", "acosh", "atanh",
                               "erf", "casadi_log1p", "casadi_expm1"), 1),
              **dict.fromkeys(("atan2", "pow", "fmod", "copysign", "hypot"), 2)}
_VAR = re.compile(r"\ba(\d+)\b")
#: CasADi's logical operators, short-circuiting (a branch, which stops gcc vectorising),
#: and their branch-free forms with the same 0/1 result (NaN is true in both)
_LOGICAL = ((re.compile(r"\((a\d+)&&(a\d+)\)"), r"((\1!=0)&(\2!=0))"),
            (re.compile(r"\((a\d+)\|\|(a\d+)\)"), r"((\1!=0)|(\2!=0))"))
_CALL = re.compile(r"\b([A-Za-z_][A-Za-z_0-9]*)\(")
_INPUT = re.compile(r"arg\[(\d+)\]\? arg\[\1\]\[(\d+)\] : 0")
_OUTPUT = re.compile(r"^if \(res\[(\d+)\]!=0\) res\[\1\]\[(\d+)\]=(.*);$")
_BODY_START = "static int casadi_f0("
_PROBE = """#include <math.h>
void probe(const double* x, double* y) {
  int s;
#pragma omp simd
  for (s = 0; s < 8; ++s) y[s] = sqrt(x[s]) * x[s] + (x[s] < 1. ? x[s] : 1.);
}
"""


@dataclass(frozen=True)
class _Statement:
    text: str  # C with lane indexing applied to inputs and outputs; variables still aNNN
    writes: int | None
    reads: tuple[int, ...]


def _statements(body: list[str]) -> list[_Statement]:
    out = []
    for raw in body:
        line = raw.strip()
        if not line or line == "return 0;" or line.startswith("casadi_real a"):
            continue
        m = _OUTPUT.match(line)
        if m:
            text = f"r{m[1]}[{m[2]}*{LANES}+s]={m[3]};"
            out.append(_Statement(text, None, tuple(int(v) for v in _VAR.findall(m[3]))))
            continue
        lhs, eq, rhs = line.partition("=")
        w = _VAR.fullmatch(lhs)
        if not eq or w is None or not rhs.endswith(";"):
            raise CompileError(f"lane kernel: unexpected generated statement {line!r}")
        rest = _INPUT.sub("", rhs)
        if "arg[" in rest or "res[" in rest or "w[" in rest:
            raise CompileError(f"lane kernel: unexpected generated statement {line!r}")
        rhs = _INPUT.sub(lambda k: f"i{k[1]}[{k[2]}*{LANES}+s]", rhs)
        for pattern, repl in _LOGICAL:
            rhs = pattern.sub(repl, rhs)
        out.append(_Statement(f"{lhs}={rhs}", int(w[1]), tuple(int(v) for v in _VAR.findall(rhs))))
    return out


def _body(text: str) -> tuple[str, list[str]]:
    """(text before CasADi's function body, the body's lines) of a one-Function source."""
    head, sep, rest = text.partition(_BODY_START)
    if not sep or _BODY_START in rest:
        raise CompileError("lane kernel: needs the C of exactly one SX Function")
    lines = rest.split("\n")[1:]
    end = lines.index("}")
    return head, lines[:end]


def _chunks(stmts: list[_Statement], size: int) -> list[list[_Statement]]:
    return [stmts[i:i + size] for i in range(0, len(stmts), size)]


def _crossing(chunks: list[list[_Statement]]) -> set[int]:
    """Variables read in a loop while their value was written in an earlier loop."""
    last_write: dict[int, int] = {}
    cross: set[int] = set()
    for c, chunk in enumerate(chunks):
        for st in chunk:
            cross.update(v for v in st.reads if last_write.get(v, c) < c)
            if st.writes is not None:
                last_write[st.writes] = c
    return cross


def _wrapper(name: str, n_args: int) -> str:
    """A ``declare simd`` function calling ``name`` lane by lane (never inlined: the
    loop then calls its vector clone and stays vectorised)."""
    params = ", ".join(f"casadi_real x{i}" for i in range(n_args))
    args = ", ".join(f"x{i}" for i in range(n_args))
    return ("#pragma omp declare simd notinbranch\n"
            f"__attribute__((noinline)) static casadi_real lane_{name}({params}) "
            f"{{ return {name}({args}); }}\n")


def _lane_calls(stmts: list[_Statement]) -> tuple[list[_Statement], list[str]]:
    """Statements with C library calls renamed to their wrappers, and the wrappers."""
    used: set[str] = set()
    out = []
    for st in stmts:
        names = set(_CALL.findall(st.text))
        unknown = names - VECTOR_CALLS - set(LANE_CALLS)
        if unknown:
            raise CompileError(f"lane kernel: no lane form of {sorted(unknown)}")
        lane = names & set(LANE_CALLS)
        used |= lane
        text = _CALL.sub(lambda k, lane=lane: f"lane_{k[1]}(" if k[1] in lane else k[0],
                         st.text)
        out.append(_Statement(text, st.writes, st.reads))
    return out, [_wrapper(n, LANE_CALLS[n]) for n in sorted(used)]


def _loop(chunk: list[_Statement], cross: set[int]) -> list[str]:
    """One ``omp simd`` loop: scalars only inside (gcc if-converts the selections of
    scalars, not of array elements), loading the crossing variables it reads before
    writing them and storing those it writes."""
    used, live_in = [], []
    for st in chunk:
        for v in st.reads:
            if v not in used:
                used.append(v)
                if v in cross:
                    live_in.append(v)
        if st.writes is not None and st.writes not in used:
            used.append(st.writes)
    stored = sorted({st.writes for st in chunk if st.writes in cross})
    lines = ["#pragma omp simd", f"  for (s = 0; s < {LANES}; ++s) {{"]
    if used:
        lines.append("    casadi_real " + ", ".join(f"a{v}" for v in sorted(used)) + ";")
    lines += [f"    a{v}=v{v}[s];" for v in live_in]
    lines += ["    " + _VAR.sub(lambda k: f"a{int(k[1])}", st.text) for st in chunk]
    lines += [f"    v{v}[s]=a{v};" for v in stored]
    return [*lines, "  }"]


def lane_kernel(fun: ca.Function, name: str, size: int = MAX_STATEMENTS) -> str:
    """C source of ``void name(const double* const* arg, double* const* res)``: ``fun``
    on :data:`LANES` samples (layout: module); dense inputs and outputs only.

    The text before the body is CasADi's (its helpers, ``casadi_sq`` and the
    like, fmin/fmax as selections); calls of :data:`LANE_CALLS` go through
    ``declare simd`` wrappers; ``size``: most statements per loop.

    Raises
    ------
    CompileError
        ``fun`` is not an SX Function with dense inputs and outputs, or its
        generated C has a form this rewriter does not know.
    """
    if not fun.is_a("SXFunction"):
        raise CompileError(f"lane kernel: {fun.name()} is not an SX Function")
    for i in range(fun.n_in()):
        if not fun.sparsity_in(i).is_dense():
            raise CompileError(f"lane kernel: input {i} of {fun.name()} is sparse")
    for i in range(fun.n_out()):
        if not fun.sparsity_out(i).is_dense():
            raise CompileError(f"lane kernel: output {i} of {fun.name()} is sparse")
    gen = ca.CodeGenerator(f"{name}.c")
    gen.add(fun)
    head, body = _body(inline_min_max(gen.dump(), required=False))
    stmts, wrappers = _lane_calls(_statements(body))
    chunks = _chunks(stmts, size)
    cross = _crossing(chunks)
    lines = [head, *wrappers,
             f"void {name}(const casadi_real* const* arg, casadi_real* const* res) {{", "  int s;"]
    # restrict: inputs, outputs and the crossing arrays do not alias (else gcc reloads)
    lines += [f"  const casadi_real* restrict i{i} = arg[{i}];" for i in range(fun.n_in())]
    lines += [f"  casadi_real* restrict r{i} = res[{i}];" for i in range(fun.n_out())]
    lines += [f"  casadi_real v{v}[{LANES}];" for v in sorted(cross)]
    for chunk in chunks:
        lines += _loop(chunk, cross)
    lines.append("}\n")
    return "\n".join(lines)


def native_opt(compiler: Compiler) -> str:
    """:data:`NATIVE_OPT` if ``compiler`` builds a lane loop with it, else :data:`SCALAR_OPT`."""
    with tempfile.TemporaryDirectory(prefix="sepcasadi-probe-") as tmp:
        src = Path(tmp) / "probe.c"
        src.write_text(_PROBE)
        try:
            proc = subprocess.run([compiler.path, *compiler.flags(NATIVE_OPT), "-c", str(src),
                                   "-o", str(Path(tmp) / "probe.o")],
                                  capture_output=True, text=True, timeout=60)
        except (OSError, subprocess.SubprocessError):
            return SCALAR_OPT
    return NATIVE_OPT if proc.returncode == 0 else SCALAR_OPT


def native_target(compiler: Compiler) -> str:
    """What ``-march=native`` means on this machine (the compiler's expanded options).

    Part of a cached library's key: a cache folder shared by two machines
    must not hand one the other's instructions.
    """
    try:
        proc = subprocess.run([compiler.path, "-march=native", "-E", "-v", "-"], input="",
                              capture_output=True, text=True, timeout=60)
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    opts = [ln for ln in proc.stderr.splitlines() if "cc1" in ln and "-march=" in ln]
    return " ".join(w for w in (opts[0].split() if opts else []) if w.startswith(("-m", "--param")))
