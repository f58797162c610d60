"""The compiled backend: the model's DAE in integrator form, and chosen outputs, as C.

CasADi 3.8 cannot compile an integrator's right-hand side through integrator
options. What works: build the DAE as a Function in the
integrator's scheme ``(t, x, z, p, u) -> (ode, alg, quad, zero)``
(:func:`dae_function`, the one builder, used by the VM too), generate C for
it *and for the derivatives the integrator asks for*, compile one shared
library, load it with :func:`casadi.external` and hand the loaded Function to
:func:`casadi.integrator`. ``casadi.external`` finds a derivative of a
function ``F`` in the same library by name:

==============================  =============================================
``jac_F``                       Jacobian: read for its sparsity pattern
                                (without it CVODES' Newton iterations met
                                NaN states), not evaluated
``fwd1_F`` / ``adj1_F``         forward / adjoint directional derivatives:
                                CVODES' Newton matrix (forward, with graph
                                colouring) and the sensitivities
``fwd1_fwd1_F``                 Jacobian-times-vector of the forward
                                sensitivity system (``ca.jacobian`` through
                                the integrator)
``fwd1_adj1_F``                 Jacobian-times-vector of the adjoint system
                                (``ca.gradient`` through the integrator)
==============================  =============================================

With these the compiled integrator gives the same states and the same first
derivatives as the symbolic one (measured: identical to the last bit on the
paper's problem); second derivatives through the integrator would need
third-order functions and fail with CasADi's "Derivatives cannot be
calculated" error.

Two forms of the DAE, both taking the FULL parameter vector (so the C
depends only on the model's structure and a ``--set`` of a value hits the
cache): plain ``f(t, x, p)`` for :func:`~sepcasadi.runtime.simulate.simulate`,
and time-scaled ``(tau, x, [p, t_end]) -> t_end f(tau t_end, x, p)`` for the
:class:`~sepcasadi.runtime.evaluator.Evaluator` (one integrator serves every
end time). Outputs (:func:`compiled_outputs`): chosen rows of the model's
outputs ``(t, x, p) -> y[rows]`` with forward and reverse derivatives. The
output map (:func:`compiled_output_map`): every output at all ``n`` grid
times in one C call, values only, what ``simulate`` evaluates; its source
has CasADi's ``fmin``/``fmax`` helpers written as selections
(:func:`inline_min_max`: gcc otherwise calls the C library ~2,000 times a
time point; the Monte Carlo kernels of :mod:`~sepcasadi.runtime.batch_rk`
get the same), and the point function's common subexpressions merged
(:func:`casadi.cse`), both with the same values.

Cache. Libraries are built and cached by
:func:`~sepcasadi.runtime.compiler.cached_library` (keyed by the C sources).
Generating the sources costs about 1 s for the DAE, so the evaluator's
libraries are first looked up under a cheap key (the serialised Function,
the compiler, the flags, CasADi's version and the generators' source;
:func:`~sepcasadi.runtime.compiler.aliased_library`, verified like every
cache entry) and only generated on a miss. Speed: the right-hand side costs 1.6 us compiled
against ~12 us on CasADi's VM; the adjoint gradient of one entry about 7 ms
instead of 38 ms.
"""

from __future__ import annotations

import hashlib
import inspect
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import casadi as ca

from sepcasadi.errors import CompileError, ProblemError
from sepcasadi.model.model import Model
from sepcasadi.runtime.compiler import (
    BASE_FLAGS,
    FAST_OPT,
    LARGE_OPT,
    Compiler,
    aliased_library,
    cached_library,
    find_compiler,
    requested_compiler,
    secure_cache_dir,
    verified_library,
)

DAE_NAME = "sepcasadi_dae"
SCALED_DAE_NAME = "sepcasadi_scaled_dae"
OUTPUTS_NAME = "sepcasadi_outputs"
OUTPUT_MAP_NAME = "sepcasadi_output_map"
RARE_OPT = "-O0"  # rarely evaluated functions: no measured loss, compiles 2-5x faster


def dae_function(model: Model, scaled: bool = False) -> ca.Function:
    """The model's ODE as a Function in CasADi's integrator scheme (full ``p``).

    ``scaled``: time scaled to ``tau in [0, 1]``, the end time ``t_end`` the
    last entry of the parameter: ``(tau, x, [p, t_end]) -> t_end f(tau t_end, x, p)``.
    Common subexpressions are merged (:func:`casadi.cse`: the same values,
    7 % fewer operations and 5 % less integration time on the paper problem).
    """
    nx, n_p = model.f.size1_in(1), model.f.size1_in(2)
    t, x, p = ca.SX.sym("t"), ca.SX.sym("x", nx), ca.SX.sym("p", n_p)
    empty = ca.SX(0, 1)
    z, u = ca.SX.sym("z", 0), ca.SX.sym("u", 0)
    if scaled:
        t_end = ca.SX.sym("t_end")
        ode, par, name = t_end * model.f(t * t_end, x, p), ca.vertcat(p, t_end), SCALED_DAE_NAME
    else:
        ode, par, name = model.f(t, x, p), p, DAE_NAME
    return ca.Function(name, [t, x, z, par, u], [ca.cse(ode), empty, empty, empty],
                       ["t", "x", "z", "p", "u"], ["ode", "alg", "quad", "zero"])


def output_rows_function(model: Model, rows: Sequence[int]) -> ca.Function:
    """``(t, x, p) -> y[rows]``: chosen rows of the model's outputs."""
    nx, n_p = model.f.size1_in(1), model.f.size1_in(2)
    t, x, p = ca.SX.sym("t"), ca.SX.sym("x", nx), ca.SX.sym("p", n_p)
    return ca.Function(OUTPUTS_NAME, [t, x, p], [model.outputs(t, x, p)[list(rows)]],
                       ["t", "x", "p"], ["y"])


def output_map_function(model: Model, n: int) -> ca.Function:
    """``(t (1, n), X (nx, n), p) -> Y (ny, n)``: every output at ``n`` times in one call.

    Values only (no derivatives): what :func:`~sepcasadi.runtime.simulate.simulate`
    evaluates on its output grid. The point function's expression graph has
    its common subexpressions merged (:func:`casadi.cse`: the same
    operations on the same operands, so the same values; 15 % fewer
    operations on the paper problem); ``p`` is shared by every time, not
    repeated.
    """
    nx, n_p = model.f.size1_in(1), model.f.size1_in(2)
    t, x, p = ca.SX.sym("t"), ca.SX.sym("x", nx), ca.SX.sym("p", n_p)
    point = ca.Function(OUTPUTS_NAME, [t, x, p], [ca.cse(model.outputs(t, x, p))],
                        ["t", "x", "p"], ["y"])
    mapped = point.map("outputs_on_grid", "serial", n, [2], [])
    T, X, P = ca.MX.sym("t", 1, n), ca.MX.sym("x", nx, n), ca.MX.sym("p", n_p)
    return ca.Function(OUTPUT_MAP_NAME, [T, X, P], [mapped(T, X, P)], ["t", "x", "p"], ["y"])


#: C99 fmin/fmax, which gcc calls as library functions (~2,000 calls a time on the paper
#: problem), written as selections with the same results (NaN operands included); ``|``
#: not ``||``: no short circuit, so no branch, and loops over samples vectorise
_INLINE_MIN_MAX = (("return fmin(x, y);", "return ((y != y) | (x < y)) ? x : y;"),
                   ("return fmax(x, y);", "return ((y != y) | (x > y)) ? x : y;"))


def inline_min_max(text: str, required: bool = True) -> str:
    """Generated C ``text`` with CasADi's fmin/fmax helpers written as selections.

    ``required``: raise if a helper is missing (CasADi's text changed); else
    only the helpers present are replaced (a source may use neither).

    Raises
    ------
    CompileError
        ``required`` and the text lacks a helper's expected body.
    """
    for old, new in _INLINE_MIN_MAX:
        if old not in text and required:
            raise CompileError(f"generated C has no {old!r}: CasADi's helpers changed")
        text = text.replace(old, new)
    return text


def output_map_sources(fun: ca.Function) -> dict[str, tuple[str, str]]:
    """C source of a mapped outputs Function (values only), fmin/fmax inlined.

    -O2 (issue 18: with ``-fno-semantic-interposition`` the helpers inline
    and -O2 is faster than -O1; ``benchmarks/bench_kernels.py``).
    """
    return {"output_map.c": (inline_min_max(_dump([fun], "output_map.c")), FAST_OPT)}


def _dump(fns: list[ca.Function], name: str) -> str:
    gen = ca.CodeGenerator(name)
    for fn in fns:
        gen.add(fn)
    return gen.dump()


def dae_sources(dae: ca.Function) -> dict[str, tuple[str, str]]:
    """C sources (file name -> (text, optimisation flag)) of the DAE and its derivatives.

    One file per group, so they compile in parallel. The right-hand side, the
    hot path, gets the faster optimisation level. The Jacobian ``jac_F`` is
    only read for its sparsity pattern (with CasADi's default
    ``jac_penalty`` the Newton matrix is assembled from forward directional
    derivatives), so it and the second derivatives, evaluated rarely, get
    -O0 (no measured loss; 3-5 times faster to compile).
    """
    return {
        "dae_f.c": (_dump([dae], "dae_f.c"), FAST_OPT),
        "dae_jac.c": (_dump([dae.jacobian()], "dae_jac.c"), RARE_OPT),
        "dae_fwd_adj.c": (_dump([dae.forward(1), dae.reverse(1)], "dae_fwd_adj.c"), LARGE_OPT),
        "dae_fwd_fwd.c": (_dump([dae.forward(1).forward(1)], "dae_fwd_fwd.c"), RARE_OPT),
        "dae_fwd_adj1.c": (_dump([dae.reverse(1).forward(1)], "dae_fwd_adj1.c"), RARE_OPT),
    }


def output_sources(fun: ca.Function) -> dict[str, tuple[str, str]]:
    """C source of an outputs Function and its first derivatives."""
    return {"outputs.c": (_dump([fun, fun.forward(1), fun.reverse(1), fun.jacobian()],
                                "outputs.c"), LARGE_OPT)}


def require_compiler(compiler: Compiler | None = None) -> Compiler:
    """``compiler``, else ``$CC`` (else ``cc``); CompileError if there is none."""
    compiler = compiler or find_compiler()
    if compiler is None:
        raise CompileError(f"needs a C compiler; {requested_compiler()!r} ($CC, else cc) "
                           "was not found: set CC, or simulation.compiled: false")
    return compiler


def compiled_dae(model: Model, compiler: Compiler | None = None) -> ca.Function:
    """The plain DAE (for ``simulate``) loaded from compiled C (compiled on a cache miss).

    Raises
    ------
    CompileError
        No compiler, or compiling failed.
    """
    lib, _ = cached_library(require_compiler(compiler), "dae",
                            dae_sources(dae_function(model)))
    return ca.external(DAE_NAME, str(lib))


def _library(stem: str, fun: ca.Function,
             sources: Callable[[], dict[str, tuple[str, str]]],
             generators: Sequence[Callable] = ()) -> Path:
    """The compiled library of ``fun``, looked up under the cheap key first (see module).

    ``generators``: the functions that write its sources (their text is part
    of the key); default :func:`dae_sources` and :func:`output_sources`.
    """
    return _keyed_library(stem, fun.serialize(), sources,
                          generators or (dae_sources, output_sources))


def _keyed_library(stem: str, fingerprint: str,
                   sources: Callable[[], dict[str, tuple[str, str]]],
                   generators: Sequence[Callable]) -> Path:
    """:func:`_library` keyed on ``fingerprint`` (a serialised Function) instead.

    The key also holds the values the generators' source only names (the
    optimisation flags, the output map's text substitutions): a change of
    those must not find the old library.
    """
    compiler = require_compiler()
    return aliased_library(f"{stem}-fn", _alias_key(compiler, stem, fingerprint, generators),
                           lambda: cached_library(compiler, stem, sources())[0])


def _alias_key(compiler: Compiler, stem: str, fingerprint: str,
               generators: Sequence[Callable]) -> str:
    """The cheap key of :func:`_keyed_library`."""
    h = hashlib.sha256()
    for part in (compiler.path, compiler.version, " ".join(BASE_FLAGS), ca.__version__, stem,
                 repr((FAST_OPT, LARGE_OPT, _INLINE_MIN_MAX)),
                 *(inspect.getsource(g) for g in generators)):
        h.update(f"{part}\n".encode())
    h.update(fingerprint.encode())
    return h.hexdigest()


def backend_cached(model: Model, rows: Sequence[int]) -> bool:
    """Whether :func:`compiled_backend` of ``model`` and ``rows`` would load from the cache
    (False: it compiles, which takes ~0.5-1.5 min; or there is no compiler)."""
    compiler = find_compiler()
    if compiler is None:
        return False
    try:
        root = secure_cache_dir()
    except ProblemError:
        return False
    for stem, fun in (("scaled_dae", dae_function(model, scaled=True)),
                      ("outputs", output_rows_function(model, rows))):
        key = _alias_key(compiler, stem, fun.serialize(), (dae_sources, output_sources))
        if not verified_library(root / f"{stem}-fn-{key[:24]}.so", key):
            return False
    return True


@dataclass(frozen=True)
class CompiledBackend:
    """The evaluator's loaded libraries (load once per run; share between evaluators).

    Attributes
    ----------
    dae
        Time-scaled DAE, integrator scheme, parameter ``[p, t_end]``.
    outputs
        ``(t, x, p) -> y[rows]``.
    rows
        Output-table rows of ``outputs``.
    """

    dae: ca.Function
    outputs: ca.Function
    rows: tuple[int, ...]


def compiled_outputs(model: Model, rows: Sequence[int] | None = None) -> ca.Function:
    """``(t, x, p) -> y[rows]`` (default every output) loaded from compiled C.

    The library is cached like the evaluator's (a first build of every
    output of the paper problem takes minutes: the clearances are ~20,000
    operations per time).

    Raises
    ------
    CompileError
        No compiler, or compiling failed.
    """
    rows = range(len(model.output_table.names)) if rows is None else rows
    out = output_rows_function(model, rows)
    return ca.external(OUTPUTS_NAME, str(_library("outputs", out, lambda: output_sources(out))))


def compiled_output_map(model: Model, n: int) -> ca.Function:
    """:func:`output_map_function` loaded from compiled C (compiled on a cache miss).

    One C call evaluates every output at the ``n`` times (paper problem, 301
    times: see ``benchmarks/README.md``; a few seconds to compile, once).

    Raises
    ------
    CompileError
        No compiler, or compiling failed.
    """
    def sources() -> dict[str, tuple[str, str]]:
        return output_map_sources(output_map_function(model, n))

    # keyed on the model's outputs and n (the map is built only on a miss)
    lib = _keyed_library(f"output_map{n}", model.outputs.serialize(), sources,
                         (output_map_function, output_map_sources, _dump))
    return ca.external(OUTPUT_MAP_NAME, str(lib))


def compiled_backend(model: Model, rows: Sequence[int]) -> CompiledBackend:
    """Compile (on a cache miss) and load the scaled DAE and the output rows ``rows``.

    Raises
    ------
    CompileError
        No compiler, or compiling failed.
    """
    dae = dae_function(model, scaled=True)
    dae_lib = _library("scaled_dae", dae, lambda: dae_sources(dae))
    out = output_rows_function(model, rows)
    out_lib = _library("outputs", out, lambda: output_sources(out))
    return CompiledBackend(ca.external(SCALED_DAE_NAME, str(dae_lib)),
                           ca.external(OUTPUTS_NAME, str(out_lib)), tuple(int(r) for r in rows))
