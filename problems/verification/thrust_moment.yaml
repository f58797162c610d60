# Thrust with a moment (test_physics_thrust.py): each body turns about a
# principal axis under a constant moment, theta(t) = M t^2 / (2 I), and its
# body-fixed thrust turns with it; the velocity is the quadrature of the
# rotated force. Core: pitching moment about y (Iyy = 40000 kg m^2, 0.84 rad
# by 1.5 s). Strap-on: nose-opening yawing moment about x_S x outward,
# a principal axis because Iyy = Izz.
base: thrust.yaml
name: verification_thrust_moment
description: Thrust and constant moments on free bodies.
core:
  thrust: {moment_B: [0.0, 30000.0, 0.0]}
strapons:
  booster:
    tail_off: {yawing_moment: 1329.0}
