"""Whether the compiled Monte Carlo kernels of a model are already in the disk cache.

The ``rk4`` backend (:mod:`sepcasadi.studies.monte_carlo_fast`) and its
CVODES fallback compile several C libraries on first use (~40 s to 1.5 min
on this machine), then load them from the cache
(:mod:`sepcasadi.runtime.compiler`) in about a second. Knowing whether a
library is cached needs its C text, which takes the build of the
trajectory Function to write; so once the kernels have been built, a small
marker is written to the cache under a cheap key of what they are made of
(:func:`kernel_key`: the model's serialised right-hand side and outputs,
the run's final time and grid, the compiler and CasADi versions and the
source of the modules that write and compile the kernels, so that any
change of those misses). ``auto`` then takes the compiled kernels at any
sample count (:func:`~sepcasadi.studies.monte_carlo_batch.resolve_backend`).

A stale marker (the libraries removed by hand) costs only a compile: the
libraries themselves are still looked up and verified by their own key.
"""

from __future__ import annotations

import hashlib
import inspect
import os
from pathlib import Path

import casadi as ca

from sepcasadi.errors import ProblemError
from sepcasadi.model.model import Model
from sepcasadi.problem.schema import Simulation
from sepcasadi.runtime import batch_rk, compiled, compiler
from sepcasadi.runtime.compiler import find_compiler, secure_cache_dir
from sepcasadi.runtime.simulate import output_grid
from sepcasadi.studies import monte_carlo_batch, monte_carlo_fast, monte_carlo_refine

STEM = "mc-kernels"
#: What the kernels are written and compiled by (their source is part of the key).
KERNEL_MODULES = (batch_rk, compiled, compiler, monte_carlo_batch, monte_carlo_fast,
                  monte_carlo_refine)


def kernel_key(model: Model, sim: Simulation) -> str | None:
    """SHA-256 of what the Monte Carlo kernels of ``model`` are made of; None: no compiler."""
    cc = find_compiler()
    if cc is None:
        return None
    h = hashlib.sha256()
    for part in (cc.path, cc.version, ca.__version__, repr(monte_carlo_fast.GRID),
                 repr(output_grid(sim).tolist()),
                 *(inspect.getsource(m) for m in KERNEL_MODULES)):
        h.update(f"{part}\n".encode())
    h.update(model.f.serialize().encode())
    h.update(model.outputs.serialize().encode())
    return h.hexdigest()


def _marker(key: str) -> Path:
    return secure_cache_dir() / f"{STEM}-{key[:24]}.ok"


def kernels_cached(model: Model, sim: Simulation) -> bool:
    """Whether the kernels of ``model`` were built before (their marker is in the cache)."""
    key = kernel_key(model, sim)
    if key is None:
        return False
    try:
        path = _marker(key)
    except ProblemError:  # an unsafe cache folder: compiling will say so
        return False
    try:
        return path.read_text().strip() == key
    except OSError:
        return False


def record_kernels(model: Model, sim: Simulation) -> None:
    """Mark the kernels of ``model`` as built (call after they loaded)."""
    key = kernel_key(model, sim)
    if key is None:
        return
    path = _marker(key)
    tmp = path.with_name(f".{path.name}.{os.getpid()}")
    tmp.write_text(key + "\n")
    os.replace(tmp, path)
