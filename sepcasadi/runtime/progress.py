"""How long-running work reports progress, without knowing how it is shown.

Studies and solvers take a :class:`Progress` (default :data:`SILENT`) and
call ``progress.task(label, total)`` to open a bar, then ``bar.update(n)``
and ``bar.close()``; ``progress.note(text)`` shows a line that stays (what
was done, e.g. a one-off compile and how long it took). The command line
passes a tqdm-backed implementation (:mod:`sepcasadi.report.progress`);
tests and the Python API pass nothing.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Protocol


class Bar(Protocol):
    """One progress bar."""

    def update(self, n: int = 1) -> None:
        """Advance by ``n`` units of work."""

    def close(self) -> None:
        """Finish the bar."""


class Progress(Protocol):
    """Opens progress bars."""

    def task(self, label: str, total: int | None = None) -> Bar:
        """A bar for ``total`` units of work (None: unknown)."""

    def note(self, text: str) -> None:
        """Show one line that stays (not a bar)."""


class _SilentBar:
    def update(self, n: int = 1) -> None:
        """Nothing to show."""

    def close(self) -> None:
        """Nothing to close."""


class _Silent:
    def task(self, label: str, total: int | None = None) -> Bar:
        """A bar that shows nothing."""
        return _SilentBar()

    def note(self, text: str) -> None:
        """Nothing to show."""


SILENT: Progress = _Silent()


def timed_step(progress: Progress, label: str) -> Callable[[], float]:
    """Open a bar ``label`` (elapsed time only) for one long step; returns ``done()``,
    which closes it, notes ``"label: N s"`` and returns the seconds taken.

    For a step that may take minutes once (a compile) and is silent otherwise.
    """
    bar = progress.task(label, None)
    tic = time.perf_counter()

    def done() -> float:
        bar.close()
        seconds = time.perf_counter() - tic
        progress.note(f"{label}: {seconds:.0f} s")
        return seconds

    return done
