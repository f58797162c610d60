# Thrust times piecewise-linear time tables (test_physics_thrust.py): the
# core's thrust ramps up linearly from zero over 1 s (quadratic velocity,
# cubic position), the tail-off is held at full value until 0.2 s (a table
# holds its end values outside), then decays linearly to zero at 0.6 s.
base: thrust.yaml
name: verification_thrust_table
description: Time-tabled core thrust ramp-up and strap-on tail-off decay.
core:
  thrust:
    table: {time: [0.0, 1.0], factor: [0.0, 1.0]}
strapons:
  booster:
    tail_off:
      table: {time: [0.2, 0.6], factor: [1.0, 0.0]}
