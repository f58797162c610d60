"""An independent numpy right-hand side of the separation model, and its clearances.

This is the model a user would write by hand, without CasADi: the same
equations as :mod:`sepcasadi.model` (the paper's Eqs. 1, 2, 5-7 with the full
inertia tensor, the springs with the softplus end of contact, core thrust and
strap-on tail-off, gravity, and the paper's free-body + interference
aerodynamics), coded from the equations, not from the CasADi sources. It
serves two purposes:

- the baseline of ``benchmarks/bench_simulate.py`` (scipy ``solve_ivp``, then
  the clearance histories on the output grid, :mod:`.clearance`);
- the independent implementation that ``tests/physics/test_baseline_agreement.py``
  (right-hand side) and ``tests/physics/test_baseline_clearance.py``
  (clearances) check the CasADi model against.

Modules: :mod:`.algebra` (cross products, DCM, tables, named parameters),
:mod:`.parts` (bodies, springs, aerodynamics), :mod:`.model` (the right-hand
side), :mod:`.clearance` (clearance histories, vectorised over time).

Every number is read by name from the parameter vector of the CasADi model
(``model.params.names`` / ``model.params.values`` or any other ``p``); the
:class:`~sepcasadi.problem.schema.Problem` only supplies the structure (which
forces are on, how many springs, which interference law, whether time tables
exist). Nothing runs on import.

State of each body (13 entries; core first, then the strap-ons in problem
order): ``r_L`` CG position in L [m], ``v_B`` CG velocity relative to L in
body axes [m/s], ``q = (q0, q1, q2, q3)`` the attitude quaternion of B
relative to L (scalar first; B is L turned by angle a about unit axis n when
q = (cos a/2, n sin a/2)), ``omega_B`` body rates [rad/s].

Equations, body i with frame B, ``C_BL`` mapping L components to B::

    dr_L/dt     = C_BL^T v_B
    dv_B/dt     = F_B / m - omega_B x v_B                       (1)
    domega_B/dt = I^-1 (M_B - omega_B x (I omega_B))            (2)
    dq/dt       = q (x) (0, omega_B) / 2 + k (1 - q.q) q        (kinematics)

with ``C_BL`` the transpose of the rotation matrix of ``q / |q|`` and ``k``
the norm-stabilisation gain ``simulation.quaternion_gain``.

Loads (``e`` is a strap-on's outward unit vector, core axes at t = 0, used
as fixed in the strap-on's axes; ``x_S = (1, 0, 0)``):

- gravity ``C_BL (m g_L)`` on every body;
- core thrust ``f(t) (F_B, M_B)``; tail-off ``f(t) (A x_S + S e, Y x_S x e)``
  with ``f`` a piecewise-linear table held at its end values (1 if absent);
- spring j between core point ``c`` (core axes) and strap-on point ``s``
  (strap-on axes), line of action ``n_C`` fixed in the core:
  ``n_L = C_CL^T n_C``, extension ``ext = (P_S - P_C) . n_L - (P_S0 - P_C0) . n_C``,
  force on the strap-on ``g k w log(1 + exp((delta0 - ext) / w)) n_L`` at its
  point ``s``, and the opposite on the core at the same (contact) point
  ``P_S`` (a collinear pair), moments about each CG; the pad gate
  ``g = (1 + tanh(100 (pad^2 - |slip|^2) / pad^2)) / 2`` with ``slip`` the
  part of ``C_CL (P_S - P_C) - (P_S0 - P_C0)`` perpendicular to ``n_C``;
- aero on each strap-on, air-relative velocity ``u_S = C_SL v_air_L + v_B``
  with ``v_air_L = V (cos a cos b, sin b, sin a cos b)``:
  ``beta = atan2(u_S . e, u_S[0])``, lateral gap opened ``d = rho - rho0``
  and aft fall ``dx`` of the strap-on CG in core axes; free body either the
  estimate ``C_N = (N_nose + N_fin) sin b cos b + X sin b |sin b|`` (each
  term at its station, side force ``-C_N``, nose-opening moment
  ``-sum C_N,k (x_k - x_ref) / l``) or linear ``a + b beta`` inside its
  range, continued beyond the edge ``e`` by ``C(e) + b (sin 2beta - sin 2e) /
  (2 cos 2e)`` plus the cross-flow term minus its tangent at ``e``;
  interference ``I0 = test(beta_cal) - C_F(beta_cal)``;
  ``C_S = k_SF C_SF + k_SI I0 g(d)`` (``g = exp(-max(d, 0)/l)`` or
  ``1 / (1 + max(d, 0)/l)^2``), ``C_YM`` likewise,
  ``C_A = k_A (C_Af + (C_A0 - C_Af) exp(-max(dx, 0) / l_A))``;
  ``q = q_inf |u_S|^2 / V^2`` (or ``q_inf`` and ``|u_S| = V`` with
  ``dynamic_pressure_model: constant``); force ``q S (-C_A x_S + C_S e)``, moment
  ``q S l C_YM (x_S x e) + (x_ref, 0, 0) x F + q S l C_mq l / (2|u_S|) w_perp``.
"""

from __future__ import annotations

from .algebra import N_STATE, dcm_quaternion
from .clearance import ClearancesNp, SurfaceNp
from .model import NumpyModel
from .parts import _free_body

__all__ = ["N_STATE", "ClearancesNp", "NumpyModel", "SurfaceNp", "_free_body", "dcm_quaternion"]
