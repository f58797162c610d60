# Spring station as a design variable (tests/studies/test_design_tipoff.py).
# design_tipoff.yaml's bodies (strap-on CG 1 m forward of the core's), the
# spring's station s on the strap-on (both its ends moved along the axis
# together: strap-on point x = s, core point x = 1 + s) and its stiffness
# designed for the least energy giving c(T) >= 0.30 m at T = 0.2 s
# (design_velocity.yaml's separation-velocity requirement). The station
# matters twice: off the line through both CGs the push turns the bodies,
# energy lost to the separation (impulse estimate: the least energy would
# maximise mu_eff, 1/mu_eff = 1/mu + s^2/I_S + (1 + s)^2/I_C, at
# s = -I_S / (I_S + I_C) = -0.13 m), and the core, pushed forward of its
# CG, turns its surface abreast of the strap-on away from it, which adds
# clearance. No closed form balances the two: the reference optimum is a
# dense scan of re-simulations (the test).
#
# The strap-on is a double cone (cones of 3 m either side of its widest
# section at its CG, a clearance station): its clearance to the core then
# changes smoothly with its tilt (the widest ring stays nearest), where a
# cylinder's nearer end would switch between fore and aft at zero tilt and
# put a kink at the optimum.
base: design_tipoff.yaml
name: verification_design_station
description: Least spring energy over stiffness and station (dense-scan reference).
strapons:
  booster:
    surface: {x_aft: -3.0, x_nose: 3.0, radius: 0.5, nose_length: 3.0, aft_length: 3.0, aft_radius: 0.0}
design:
  objective: energy
  robust: false
  budget: null
  variables:
    - name: stiffness
      parameters: ["strapons.booster.springs.0.stiffness"]
      low: 1.0e5
      high: 5.0e6
    - name: station
      shift: true
      parameters: ["strapons.booster.springs.0.strapon_point_S.0",
                   "strapons.booster.springs.0.core_point_C.0"]
      low: -1.0
      high: 1.0
  requirements:
    min_clearance_m: 0.0
    clearance_at_clear_m: 0.3
    max_tipoff_rate_deg_s: null
