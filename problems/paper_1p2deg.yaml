# The wind-tunnel test condition of Table 1: the paper's configuration at
# 1.2 deg angle of attack (zero gap, just prior to separation). Everything
# else is the 4-deg problem's (same assumptions, see that file).
base: paper_4deg.yaml
name: paper_1p2deg
description: >-
  The paper's configuration at the 1.2 deg test incidence of Table 1, used to
  check the calibrated zero-gap model against the test averages.
environment:
  angle_of_attack_deg: 1.2
