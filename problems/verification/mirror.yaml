# The paper's configuration made mirror-symmetric about the x-y plane
# (z -> -z) with every force on, aerodynamics included
# (test_physics_symmetry.py). Changes from paper_4deg.yaml:
# - zero angle of attack, gravity and stack rates in the mirror plane (the
#   stack yaw rate r is a pseudovector normal to it: allowed);
# - the windward strap-on's Table-1 data are the leeward one's, at mirrored
#   vehicle incidences (-1.2, -4.0 deg): in its own separation plane it then
#   sees the same incidences and calibrates to the same fits. (Identical
#   entries at +1.2, +4.0 deg would NOT be mirror images: the windward
#   strap-on sees beta = +1.2 deg where the leeward one sees -1.2 deg.);
# - inertia products, mirrored: I_wind = M I_lee M, M = diag(1, 1, -1), so
#   I_xz and I_yz change sign; the core's I_xy is its own mirror image;
# - a core yawing moment (about z: mirror-invariant).
# Springs and tail-off are already mirror images in the paper file.
base: ../paper_4deg.yaml
name: verification_mirror
description: Mirror-symmetric two-strap-on separation with aerodynamics on.
environment:
  angle_of_attack_deg: 0.0
  gravity_L: [-8.452, 0.5, 0.0]
stack_rates_deg_s: [0.0, 0.0, 0.5]
core:
  inertia_B: [[2600.0, 900.0, 0.0], [900.0, 7.6e5, 0.0], [0.0, 0.0, 7.6e5]]
  thrust: {moment_B: [0.0, 0.0, 2000.0]}
strapons:
  leeward:
    inertia_B: [[450.0, 30.0, -60.0], [30.0, 16900.0, 80.0], [-60.0, 80.0, 16700.0]]
  windward:
    inertia_B: [[450.0, 30.0, 60.0], [30.0, 16900.0, -80.0], [60.0, -80.0, 16700.0]]
    aero:
      calibration_incidence_deg: -1.2
      tests:
        - incidence_deg: -1.2
          C_S: {top: [0.24, 0.27], bottom: [0.27, 0.31]}
          C_YM: {top: [0.36, 0.37], bottom: [0.40, 0.33]}
        - incidence_deg: -4.0
          C_S: {top: [0.26, 0.26], bottom: [0.26, 0.29]}
          C_YM: {top: [0.49, 0.45], bottom: [0.45, 0.40]}
