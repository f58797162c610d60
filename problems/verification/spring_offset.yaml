# One spring off the line of centres, oblique to it, between bodies with full
# (non-diagonal) inertia tensors (test_physics_springs.py). The push is short
# and small (2.5 mm stroke) so the bodies turn only ~1e-3 rad while it lasts,
# and the impulses follow, to ~1e-4 (first order in that angle), the closed
# form of an impact with effective mass
#   1/mu_eff = 1/m1 + 1/m2 + sum over bodies (r x n)^T I^-1 (r x n)
# (r: contact point from the body's CG, n: line of action):
#   J = x0 sqrt(k mu_eff), dv_i = +-J n / m_i, dh_i = +-J r_i x n.
# The smoothing width is scaled with the stroke (w / x0 = 2e-4).
base: two_body.yaml
name: verification_spring_offset
description: Off-centre oblique spring between two bodies with full inertia tensors.
simulation: {t_final: 0.04, n_output: 41, contact_smoothing: 5.0e-7}
forces: {springs: true}
core:
  inertia_B:
    - [1000.0, -150.0, 200.0]
    - [-150.0, 4000.0, 300.0]
    - [200.0, 300.0, 4500.0]
strapons:
  booster:
    inertia_B:
      - [300.0, 40.0, -60.0]
      - [40.0, 1500.0, 90.0]
      - [-60.0, 90.0, 1400.0]
    springs:
      - stiffness: 2.0e6
        compression: 0.0025
        # contact point at L (1.2, 0.3, 0.9): 0.2 m outside the core, on the
        # strap-on at (1.2, 0.3, -0.2) from its CG; the line of action
        # (0, 0.28, 0.96) passes through both attachment points.
        core_point_C: [1.2, 0.244, 0.708]
        strapon_point_S: [1.2, 0.3, -0.2]
        direction_C: [0.0, 0.28, 0.96]
