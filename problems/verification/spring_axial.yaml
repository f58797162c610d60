# One spring on the line of centres, nothing else (test_physics_springs.py).
# Closed form of the ideal (unsmoothed) contact, mu = m1 m2 / (m1 + m2) = 1600 kg:
#   separation velocity x0 sqrt(k / mu) = 2.25 m/s
#   contact time        (pi / 2) sqrt(mu / k) = 62.83 ms
#   released energy     k x0^2 / 2 = 4050 J, all kinetic
# The contact smoothing is left at its default (0.1 mm): energy excess
# (pi^2 / 3)(w / x0)^2 = 4.1e-6.
base: two_body.yaml
name: verification_spring_axial
description: Two bodies pushed apart by one spring on the line of centres.
forces: {springs: true}
strapons:
  booster:
    springs:
      - stiffness: 1.0e6          # [N/m]
        compression: 0.09         # [m] x0
        core_point_C: [0.0, 0.0, 0.5]     # core surface, on the line of centres
        strapon_point_S: [0.0, 0.0, -0.5] # strap-on surface, facing it
