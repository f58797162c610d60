# Tip-off-rate requirement (tests/studies/test_design_tipoff.py). The
# strap-on's CG sits 1 m forward of the core's (cg_L x = 1), and the one
# spring acts at the strap-on's CG and 1 m forward of the core's: it turns
# only the core. Impulse closed form (spring_offset.yaml; a short push, the
# bodies turn ~1e-3 rad while it lasts): core lever r x n = (0, -1, 0),
#   1/mu_eff = 1/8000 + 1/2000 + 1/40000 = 6.5e-4 kg^-1,
#   J = delta sqrt(k mu_eff),  tip-off rate = J * 1 m / 40000 kg m^2 (nose out),
# linear in the compression delta at fixed stiffness k = 1e6 N/m.
# Max-min design (design_maxmin.yaml): the largest margin (the clearance at
# release, ~0.10 m + delta) within 2000 J; the budget alone gives delta =
# 63.2 mm and a tip-off rate of 3.6 deg/s, so the 2 deg/s limit binds first:
# delta ~ 63.2 mm * 2 / 3.6.
base: spring_axial.yaml
name: verification_design_tipoff
description: Largest margin within an energy budget and a tip-off-rate limit.
# CasADi's VM: the model is small (no compile of its own for the tests).
simulation: {compiled: false}
strapons:
  booster:
    cg_L: [1.0, 0.0, 1.1]
    springs:
      - stiffness: 1.0e6
        compression: 0.09
        core_point_C: [1.0, 0.0, 0.5]
        strapon_point_S: [0.0, 0.0, -0.5]
design:
  objective: max_margin
  robust: false
  budget: {energy: 2000.0}
  variables:
    - name: compression
      parameters: ["strapons.booster.springs.0.compression"]
      low: 0.02
      high: 0.2
  requirements:
    min_clearance_m: 0.0
    max_tipoff_rate_deg_s: 2.0
