# Worst-case test problem: the paper's configuration (estimate reading, whose
# windward strap-on closes on the core) over a short run, with a
# small uncertainty box (four entries, 16 corners) so the worst-case study
# runs in seconds. Used by tests/studies/test_worst_case.py.
base: ../paper_4deg_estimate.yaml
name: worst_case_short
description: >-
  Paper configuration, 0.6 s run, clearance metric over [0.4, 0.6] s; box of
  three windward aero multipliers (+-25 %) and the windward strap-on mass.

simulation:
  t_final: 0.6
  n_output: 61              # 10 ms grid

analysis:
  window: [0.4, 0.6]

uncertainty:
  aero: false               # not all ten multipliers: only those listed below
  parameters:
    - {parameter: strapons.windward.aero.multipliers.C_SF, low: 0.75, high: 1.25}
    - {parameter: strapons.windward.aero.multipliers.C_SI, low: 0.75, high: 1.25}
    - {parameter: strapons.windward.aero.multipliers.C_YMF, low: 0.75, high: 1.25}
    - {parameter: strapons.windward.mass, low: 1800.0, high: 2200.0}
