"""The one-off compile of a study's evaluator, shown while it runs and noted after.

A first run on a machine (or after a model change) compiles the evaluator's
C (:func:`~sepcasadi.runtime.compiled.compiled_backend`: 0.5-1.5 min);
later runs load it from the cache in well under a second. A study calls
:func:`compile_step` before building its evaluator and the returned
``done()`` after: on a cache miss the user sees a bar ``compiling ...
(one-off, cached)`` with the elapsed time, then a line with how long it
took, instead of a silent minute; on a hit nothing is shown.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

from sepcasadi.model.model import Model
from sepcasadi.runtime.compiled import backend_cached
from sepcasadi.runtime.progress import Progress, timed_step


def compile_step(progress: Progress, what: str, model: Model, outputs: Sequence[str],
                 compiled: bool) -> Callable[[], float | None]:
    """Open the compile bar if the compiled evaluator of ``outputs`` is not cached.

    Returns ``done()``: closes the bar and notes the seconds (which it returns;
    None when nothing was compiled).
    """
    rows = [model.output_table.index(o) for o in outputs]
    if not compiled or backend_cached(model, rows):
        return lambda: None
    return timed_step(progress, f"compiling {what} (one-off, cached)")
