# The Table 1 test condition (1.2 deg angle of attack, zero gap) with the
# estimate reading of the free-body data: paper_1p2deg.yaml's twin, for the
# two readings side by side (see paper_4deg.yaml, FREE-BODY READING).
base: paper_4deg_estimate.yaml
name: paper_1p2deg_estimate
description: >-
  The paper's configuration at the 1.2 deg test incidence of Table 1 with the
  finless geometric estimate of the free-body aerodynamics.
environment:
  angle_of_attack_deg: 1.2
