"""Each strap-on's tip-off rate: in the design NLP (from samples) and on re-simulation (exact).

Definition (:mod:`sepcasadi.problem.design`): the rate of the strap-on's
opening angle ``a = <strapon>.opening_angle`` (its axis from the core's, in
the separation plane, positive nose out) at the end of its spring stroke
``t_r`` (the first time its stroke left reaches zero): ``da/dt (t_r)``, the
component of its angular velocity relative to the core about the normal of
the separation plane.

Re-simulation (:class:`TipoffCheck`): ``da/dt = (da/dx) f(t, x, p)`` exactly,
on the model's symbolic outputs and right-hand side, at the state at the
reported ``t_release_s`` (cubic Hermite between output samples, error
``h^4 |x''''| / 384``); beside it the norm of the whole relative angular
velocity ``|omega_S - C_SC omega_C|`` there (roll and out-of-plane parts
included).

Design NLP (:func:`grid_tipoff_function`): the NLP sees only sampled output
histories, so ``da/dt (t_r)`` is the derivative at ``t_r`` of the quadratic
through the first three samples at or after the bracket ``[t_k, t_k+1]``
of the release (``t_k < t_r <= t_k+1``: samples ``k+1 .. k+3``). After
release only the aerodynamic and thrust moments turn the bodies, so the
quadratic's error is ``O(dt^2 |a'''|)`` (on the paper problem's 5 ms grid,
below 1e-3 deg/s); the spring phase, where ``a''`` is large, is not used.
The expression is smooth in the samples and ``t_r`` while the bracket
holds; when ``t_r`` crosses a sample time the samples used shift by one
and the value jumps by ``O(dt^2 |a'''|)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from sepcasadi import names
from sepcasadi.model.model import Model
from sepcasadi.model.rigid_body import BodyState
from sepcasadi.runtime.hazard import HazardMetric
from sepcasadi.runtime.hermite import OutputRows
from sepcasadi.runtime.simulate import Trajectory


def opening_outputs(model: Model) -> tuple[str, ...]:
    """The opening-angle output of every strap-on (model order)."""
    return tuple(names.output(s, "opening_angle") for s in model.strapon_names)


def _quadratic_slope(t: ca.SX, ts: np.ndarray, a: list[ca.SX]) -> ca.SX:
    """Derivative at ``t`` of the quadratic through ``(ts[i], a[i])``, i = 0, 1, 2."""
    t0, t1, t2 = (float(v) for v in ts)
    return (a[0] * (2 * t - t1 - t2) / ((t0 - t1) * (t0 - t2))
            + a[1] * (2 * t - t0 - t2) / ((t1 - t0) * (t1 - t2))
            + a[2] * (2 * t - t0 - t1) / ((t2 - t0) * (t2 - t1)))


def grid_tipoff_function(grid: np.ndarray) -> ca.Function:
    """``(a, s, t_r) -> da/dt (t_r)`` from samples on ``grid`` (module docstring).

    ``a`` opening angle [rad], ``s`` stroke left [m] (n, 1) each; ``t_r`` the
    release time [s] (the hazard metric's, from the same samples). A stroke
    done at the first sample uses samples 0-2; one never done, the last three.
    """
    grid = np.asarray(grid, dtype=float)
    n = len(grid)
    if n < 4:
        raise ValueError("the tip-off rate needs at least 4 output samples")
    a, s, t_r = ca.SX.sym("a", n), ca.SX.sym("s", n), ca.SX.sym("t_r")
    nonpos = s <= 0
    alive = ca.cumsum(nonpos) == 0  # stroke left > 0 at every sample up to k
    bracket = alive[:-1] * nonpos[1:]  # release in [t_k, t_k+1]

    def slope(first: int) -> ca.SX:
        j = min(max(first, 0), n - 3)
        return _quadratic_slope(t_r, grid[j:j + 3], [a[j], a[j + 1], a[j + 2]])

    inner = sum((bracket[k] * slope(k + 1) for k in range(n - 1)), ca.SX(0))
    rate = ca.if_else(nonpos[0], slope(0), ca.if_else(alive[-1], slope(n - 3), inner))
    return ca.Function("tipoff_grid", [a, s, t_r], [rate], ["a", "s", "t_r"], ["rate"])


@dataclass(frozen=True)
class StraponTipoff:
    """One strap-on's tip-off at the end of its spring stroke (re-simulation)."""

    name: str
    t_release_s: float
    rate_rad_s: float  # d(opening_angle)/dt, + nose out
    relative_rate_norm_rad_s: float  # |omega_S - C_SC omega_C|

    def as_summary(self) -> dict[str, float | str]:
        """summary.json entry (degrees at the edge)."""
        return {"t_release_s": self.t_release_s,
                "tipoff_rate_deg_s": float(np.degrees(self.rate_rad_s)),
                "relative_rate_norm_deg_s": float(np.degrees(self.relative_rate_norm_rad_s))}


class TipoffCheck:
    """``(t, x, p) -> [da/dt, |omega_rel|]`` of every strap-on, built once per model."""

    def __init__(self, model: Model) -> None:
        t, x, p = (ca.SX.sym("t"), ca.SX.sym("x", model.f.size1_in(1)),
                   ca.SX.sym("p", model.f.size1_in(2)))
        y = model.outputs(t, x, p)
        rows = [model.output_table.index(o) for o in opening_outputs(model)]
        xdot = model.f(t, x, p)
        core = BodyState.from_vector(x[model.state_slice(model.core_name)])
        rates, norms = [], []
        for s, r in zip(model.strapon_names, rows, strict=True):
            rates.append(ca.jtimes(y[r], x, xdot) + ca.jacobian(y[r], t))
            body = BodyState.from_vector(x[model.state_slice(s)])
            w_rel_S = body.omega_B - body.C_BL @ core.C_BL.T @ core.omega_B
            norms.append(ca.norm_2(w_rel_S))
        self.model = model
        self.rows = OutputRows(model, rows)
        self.function = ca.Function("tipoff_exact", [t, x, p],
                                    [ca.vertcat(*rates), ca.vertcat(*norms)])

    def at_release(self, traj: Trajectory, hazard: HazardMetric) -> tuple[StraponTipoff, ...]:
        """Every strap-on's tip-off at its reported ``t_release_s``."""
        between = self.rows.on(traj)
        out = []
        for body in hazard.bodies:
            j = self.model.strapon_names.index(body.name)
            rate, norm = (np.array(v).ravel() for v in self.function(
                body.t_release_s, between.state(body.t_release_s), traj.p))
            out.append(StraponTipoff(body.name, body.t_release_s, float(rate[j]),
                                     float(norm[j])))
        return tuple(out)
