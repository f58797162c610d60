# Constant thrust, nothing else (test_physics_thrust.py): the core's thrust
# along its axis and the strap-on's tail-off (axial + side, no moment), so
# neither body turns and v = F t / m, r = r0 + F t^2 / (2 m) in closed form.
# The strap-on sits on an oblique outward direction to exercise the
# separation-plane axes.
base: two_body.yaml
name: verification_thrust
description: Constant core thrust and strap-on tail-off on free bodies.
simulation: {t_final: 1.5, n_output: 151}
forces: {thrust: true}
core:
  thrust: {force_B: [364000.0, 0.0, 0.0]}
strapons:
  booster:
    cg_L: [0.0, 0.66, 0.88]       # 1.1 m along outward_C
    outward_C: [0.0, 0.6, 0.8]
    tail_off: {axial: 2700.0, side: -391.0}
