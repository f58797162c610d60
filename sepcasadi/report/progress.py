"""Progress bars on stderr with tqdm, for the command line.

Implements :class:`sepcasadi.runtime.progress.Progress`. Bars show only when
stderr is a terminal and the user did not ask for ``--quiet``; otherwise
:func:`terminal_progress` returns :data:`~sepcasadi.runtime.progress.SILENT`,
so logs and pipes stay clean.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from typing import TextIO

from tqdm import tqdm

from sepcasadi.runtime.progress import SILENT, Bar, Progress


class TqdmBar:
    """One tqdm bar (a counter with elapsed time when the total is unknown)."""

    def __init__(self, label: str, total: int | None, stream: TextIO) -> None:
        self._bar = tqdm(total=total, desc=label, file=stream, leave=False,
                         dynamic_ncols=True, mininterval=0.2)

    def update(self, n: int = 1) -> None:
        """Advance by ``n`` units of work."""
        self._bar.update(n)

    def close(self) -> None:
        """Remove the bar from the terminal."""
        self._bar.close()


class TqdmProgress:
    """Opens tqdm bars on ``stream`` (stderr by default)."""

    def __init__(self, stream: TextIO | None = None) -> None:
        self._stream = sys.stderr if stream is None else stream

    def task(self, label: str, total: int | None = None) -> Bar:
        """A bar for ``total`` units of work (None: unknown)."""
        return TqdmBar(label, total, self._stream)

    def note(self, text: str) -> None:
        """One line on the stream, above any bar (``tqdm.write``)."""
        tqdm.write(f"sepcasadi: {text}", file=self._stream)


def terminal_progress(quiet: bool = False, stream: TextIO | None = None) -> Progress:
    """tqdm bars on ``stream`` (stderr) if it is a terminal and not ``quiet``; else silent."""
    stream = sys.stderr if stream is None else stream
    isatty = getattr(stream, "isatty", None)
    if quiet or isatty is None or not isatty():
        return SILENT
    return TqdmProgress(stream)


class _CancellableBar:
    def __init__(self, bar: Bar, cancelled: Callable[[], bool]) -> None:
        self._bar, self._cancelled = bar, cancelled

    def update(self, n: int = 1) -> None:
        """Advance, or raise KeyboardInterrupt if the run was interrupted meanwhile."""
        if self._cancelled():
            raise KeyboardInterrupt
        self._bar.update(n)

    def close(self) -> None:
        """Close the inner bar."""
        self._bar.close()


class CancellableProgress:
    """Wraps a Progress so that every ``task`` and ``update`` is a cancellation point.

    CasADi turns a Ctrl-C inside an integrator or IPOPT callback into an
    evaluation failure that the solver may recover from; the interrupt is
    then lost. With this wrapper the next progress report after a Ctrl-C
    raises KeyboardInterrupt in the study's own Python code.
    """

    def __init__(self, inner: Progress, cancelled: Callable[[], bool]) -> None:
        self._inner, self._cancelled = inner, cancelled

    def task(self, label: str, total: int | None = None) -> Bar:
        """A bar of the inner Progress that checks for an interrupt on each update."""
        if self._cancelled():
            raise KeyboardInterrupt
        return _CancellableBar(self._inner.task(label, total), self._cancelled)

    def note(self, text: str) -> None:
        """The inner Progress's note."""
        self._inner.note(text)
