"""Smooth approximations used where the physics is non-smooth."""

from __future__ import annotations

import casadi as ca


def softplus(z: ca.SX, width: ca.SX | float) -> ca.SX:
    """``width * log(1 + exp(z / width))``, a smooth ``max(z, 0)``.

    Its excess over ``max(z, 0)`` is at most ``width * log 2`` (at z = 0) and
    integrates to ``width**2 * pi**2 / 6`` over the real line; written in
    the overflow-free form.
    """
    u = z / width
    return width * (ca.fmax(u, 0) + ca.log1p(ca.exp(-ca.fabs(u))))
