"""Helpers shared by tests of several folders (fixtures live in conftest.py)."""

from __future__ import annotations

import casadi as ca
import numpy as np

from sepcasadi.model.frames import quaternion_from_euler321
from sepcasadi.solvers.formulation import EntryFamily, structurally_constant


def pitch_quaternion(theta: float) -> np.ndarray:
    """Attitude quaternion of a pure pitch ``theta`` [rad] (3-2-1 angles (0, theta, 0))."""
    return np.array(quaternion_from_euler321(ca.DM([0.0, theta, 0.0]))).ravel()


def toy_family(entries: ca.Function) -> EntryFamily:
    """An EntryFamily of the entries of ``entries(theta)`` (a column), one-hot selected."""
    n_th = entries.size1_in(0)
    n_e = entries.size1_out(0)
    th, q = ca.MX.sym("th", n_th), ca.MX.sym("q", n_e)
    objective = ca.Function("toy", [th, q], [ca.dot(q, entries(th))])
    return EntryFamily(objective, entries, np.eye(n_e), structurally_constant(entries),
                       tuple(f"e{i}" for i in range(n_e)))


def interrupt_chunk(monkeypatch, k: int) -> None:
    """Make the Monte Carlo's k-th chunk raise KeyboardInterrupt (as Ctrl-C would)."""
    from sepcasadi.studies import monte_carlo_eval

    calls = {"n": 0}
    original = monte_carlo_eval.SampleEvaluator.run_chunk

    def flaky(self, seed, start, stop, shift=None):
        calls["n"] += 1
        if calls["n"] == k:
            raise KeyboardInterrupt
        return original(self, seed, start, stop, shift)

    monkeypatch.setattr(monte_carlo_eval.SampleEvaluator, "run_chunk", flaky)
