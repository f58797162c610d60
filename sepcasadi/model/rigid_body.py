"""Rigid-body equations of motion, paper Eqs. (1), (2), (5)-(7).

State of one body (12 entries, in this order):
``r_L`` position of the centre of mass in L [m], ``v_B`` its velocity
relative to L in body axes [m/s], ``euler`` (phi, theta, psi) [rad],
``omega_B`` body rates [rad/s]. L is inertial (it moves uniformly with the
vehicle velocity at separation), so ``v_B`` is an inertial velocity.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca

from sepcasadi.model.frames import dcm_from_euler321, euler321_rates

STATE_NAMES: tuple[tuple[str, str], ...] = (
    ("x_L", "m"), ("y_L", "m"), ("z_L", "m"),
    ("u_B", "m/s"), ("v_B", "m/s"), ("w_B", "m/s"),
    ("phi", "rad"), ("theta", "rad"), ("psi", "rad"),
    ("p_B", "rad/s"), ("q_B", "rad/s"), ("r_B", "rad/s"),
)
N_STATE = len(STATE_NAMES)


@dataclass(frozen=True)
class BodyState:
    """Symbolic views into one body's slice of the state vector."""

    r_L: ca.SX
    v_B: ca.SX
    euler: ca.SX
    omega_B: ca.SX

    @classmethod
    def from_vector(cls, x: ca.SX) -> BodyState:
        """Split a 12-vector into its parts."""
        return cls(x[0:3], x[3:6], x[6:9], x[9:12])

    @property
    def C_BL(self) -> ca.SX:
        """Direction-cosine matrix mapping L to B."""
        return dcm_from_euler321(self.euler)

    def point_L(self, offset_B: ca.SX) -> ca.SX:
        """Position in L [m] of a point fixed in the body at ``offset_B`` from the CG."""
        return self.r_L + self.C_BL.T @ offset_B

    def point_velocity_L(self, offset_B: ca.SX) -> ca.SX:
        """Velocity relative to L, in L components [m/s], of a body-fixed point."""
        return self.C_BL.T @ (self.v_B + ca.cross(self.omega_B, offset_B))


def rigid_body_derivative(
    state: BodyState, mass: ca.SX, inertia_B: ca.SX, force_B: ca.SX, moment_B: ca.SX
) -> ca.SX:
    """Time derivative of one body's 12-state.

    Parameters
    ----------
    state
        The body's state.
    mass
        Mass [kg].
    inertia_B
        Inertia tensor about the CG in body axes [kg m^2], full 3x3.
    force_B, moment_B
        Resultant external force [N] and moment about the CG [N m], body axes.
    """
    v_B, omega_B = state.v_B, state.omega_B
    dr_L = state.C_BL.T @ v_B
    dv_B = force_B / mass - ca.cross(omega_B, v_B)  # Eq. (1)
    gyro = ca.cross(omega_B, inertia_B @ omega_B)
    domega_B = ca.solve(inertia_B, moment_B - gyro)  # Eq. (2)
    deuler = euler321_rates(state.euler, omega_B)  # Eqs. (5)-(7)
    return ca.vertcat(dr_L, dv_B, deuler, domega_B)
