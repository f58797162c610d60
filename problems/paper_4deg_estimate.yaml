# The paper's configuration with the other data-consistent reading of its
# unprinted free-body figures (Figs. 3-4): the finless geometric *estimate*.
# Everything else is paper_4deg.yaml's (its FREE-BODY READING comment gives the
# reasoning for both readings; that file takes the *inferred* one).
base: paper_4deg.yaml
name: paper_4deg_estimate
description: >-
  Nominal separation at 4 deg incidence (paper Table 2, Figs. 6-8) with the
  finless geometric estimate of the strap-ons' free-body aerodynamics.

strapons:
  leeward:
    aero: &aero_estimate
      # FREE-BODY READING: estimate. The paper's free-body data (its Figs. 3-4, tests of
      # each strap-on alone) are not printed, and no public source we found
      # gives them; the paper says they "can be generated analytically or
      # experimentally". So: the analytic estimate from this strap-on's
      # geometry (surface: 10 m long, 1 m diameter, 1.5 m nose), slender-body
      # nose normal force (2/rad on the cross-section, at 2/3 of a cone nose)
      # plus Allen & Perkins' viscous cross-flow (C_dc 1.2, eta from L/D = 10).
      # Cone nose: the shape the clearance surface uses. Fins: whether the
      # ASLV strap-ons (SLV-3 first stages) carried fins could not be
      # established from public material; the paper's "gas-tank attachments"
      # are the strap-ons' secondary-injection TVC tanks (its Ref. 4), i.e.
      # they were steered by thrust vectoring, so none are modelled (finless
      # is the destabilising case; add free_body.fins to study them). The
      # critical-slope study (results/paper_4deg/critical_slope) shows how the
      # verdict depends on this choice. Against Table 1 it misses the 4 deg
      # windward C_YM by 0.82 (-0.044 against 0.772): the 4 deg column stays
      # its independent check (the base file's inferred reading fits it).
      free_body:
        form: estimate
        source: slender-body nose + Allen & Perkins cross-flow (NACA TR-1048), finless
        estimate:
          nose_shape: cone
          crossflow_drag: 1.2     # subcritical circular cylinder in cross-flow
      # ASSUMPTION: beyond 30 deg of sideslip no model here is trusted (the
      # cross-flow estimate holds further, but the zero-gap interference and
      # the quasi-steady premise do not): runs beyond it carry a warning.
      beta_max_deg: 30.0
  windward:
    aero: *aero_estimate

# Monte Carlo: the base file's dispersions with the estimate's own free-body
# parameters (a list replaces the base's whole list, so all entries are
# restated; only the free-body entries and the CG-offset lists differ).
# Each entry is one independent draw; a group of parameters shares it. Every
# number is an ASSUMPTION (the paper has no dispersions) with its reasoning;
# "3 sigma" means the normal is truncated there (truncate_sigma: 3, default).
dispersions:
  n: 10000
  seed: 2026
  requirement_m: 0.0          # a sample fails on contact (the hazard metric's collision)
  entries:
    # ---- shared by both strap-ons ----
    # Dynamic pressure: ASSUMPTION +-10 % (3 sigma): trajectory and
    # atmosphere dispersions at separation (Table 2's 30 kPa vs 44 kPa of the
    # standard atmosphere at Mach 2.1, 14 km, shows how uncertain q is).
    - parameters: ["environment.dynamic_pressure"]
      distribution: normal
      relative: true
      sigma: 0.033
    # Free-body data: one analytic estimate for two identical bodies, so its
    # error is common to both (a group over the strap-ons). ASSUMPTION: the
    # slender-body nose slope +-10 % (3 sigma; linear theory against cone
    # data at Mach 2), the cross-flow term +-20 % (Allen & Perkins' C_dc and
    # eta are empirical).
    - parameters: ["strapons.leeward.aero.free_body.nose_normal_slope",
                   "strapons.windward.aero.free_body.nose_normal_slope"]
      distribution: normal
      relative: true
      sigma: 0.033
    - parameters: ["strapons.leeward.aero.free_body.crossflow_coefficient",
                   "strapons.windward.aero.free_body.crossflow_coefficient"]
      distribution: normal
      relative: true
      sigma: 0.0667
    # Initial rates W0 [rad/s] of the stack: ASSUMPTION 0.5 deg/s (3 sigma)
    # per axis, the attitude controller's limit cycle at separation (the
    # nominal file takes W0 = 0).
    - parameters: ["stack_rates[0]"]
      distribution: normal
      sigma: 0.00291
    - parameters: ["stack_rates[1]"]
      distribution: normal
      sigma: 0.00291
    - parameters: ["stack_rates[2]"]
      distribution: normal
      sigma: 0.00291
    # ---- leeward strap-on (its own hardware: independent of the other one) ----
    # Springs: ASSUMPTION, precision helical compression springs, rate
    # tolerance +-5 % (3 sigma; commercial die springs are +-10 %, a flight
    # separation spring is made to the tighter class). The two springs of a
    # pair come from one lot and are matched as a set: fully correlated.
    - parameters: ["strapons.leeward.springs.0.stiffness", "strapons.leeward.springs.1.stiffness"]
      distribution: normal
      relative: true
      sigma: 0.0167
    - parameters: ["strapons.leeward.springs.2.stiffness", "strapons.leeward.springs.3.stiffness"]
      distribution: normal
      relative: true
      sigma: 0.0167
    # Compression (the stroke, 90 mm, Table 2): ASSUMPTION +-3 mm (3 sigma),
    # the preload shim and attachment tolerances; one setting per pair.
    - parameters: ["strapons.leeward.springs.0.compression", "strapons.leeward.springs.1.compression"]
      distribution: normal
      sigma: 0.001
    - parameters: ["strapons.leeward.springs.2.compression", "strapons.leeward.springs.3.compression"]
      distribution: normal
      sigma: 0.001
    # Mass: ASSUMPTION +-3 % (3 sigma) of the 2.2 t burnt-out mass (+-66 kg):
    # residual propellant and insulation char at burn-out vary motor to motor.
    - parameters: ["strapons.leeward.mass"]
      distribution: normal
      relative: true
      sigma: 0.01
    # Inertias: ASSUMPTION +-5 % (3 sigma) transverse (Iyy = Izz together: a
    # body of revolution), +-10 % roll (the thin-shell estimate is rougher).
    - parameters: ["strapons.leeward.inertia_B[1,1]", "strapons.leeward.inertia_B[2,2]"]
      distribution: normal
      relative: true
      sigma: 0.0167
    - parameters: ["strapons.leeward.inertia_B[0,0]"]
      distribution: normal
      relative: true
      sigma: 0.033
    # Axial CG offset: ASSUMPTION +-6 cm (3 sigma), where the residual
    # propellant lies. The CG moves by -d within a body whose geometry stays
    # in place: the CG's position in L by -d, every point given relative to
    # the CG (surface ends, spring points, aero reference and centres of
    # pressure) by +d; one draw, the scales give the signs.
    - parameters: ["strapons.leeward.cg_L[0]", "strapons.leeward.surface.x_aft", "strapons.leeward.surface.x_nose",
                   "strapons.leeward.springs.0.strapon_point_S[0]", "strapons.leeward.springs.1.strapon_point_S[0]",
                   "strapons.leeward.springs.2.strapon_point_S[0]", "strapons.leeward.springs.3.strapon_point_S[0]",
                   "strapons.leeward.aero.moment_reference_x", "strapons.leeward.aero.free_body.nose_cp_x",
                   "strapons.leeward.aero.free_body.crossflow_cp_x"]
      scales: [-1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0]
      distribution: normal
      sigma: 0.02
    # Tail-off thrust: ASSUMPTION +-20 % (3 sigma): the tail-off is the least
    # repeatable part of a solid motor's thrust trace (sliver burn-out).
    - parameters: ["strapons.leeward.tail_off.axial"]
      distribution: normal
      relative: true
      sigma: 0.0667
    # Thrust misalignment: ASSUMPTION 0.3 deg (3 sigma; solid-motor nozzle
    # alignment specifications are 0.1-0.25 deg, plus the nozzle's
    # deflection under load) in the separation plane. An angle e [rad] tilts
    # the 2.7 kN tail-off: side force +2700 e [N], and about the CG, 5 m
    # ahead of the nozzle exit, yawing moment -5 * 2700 e [N m]
    # (r x F with r = -5 x_S): one draw, the scales give the loads.
    - parameters: ["strapons.leeward.tail_off.side", "strapons.leeward.tail_off.yawing_moment"]
      scales: [2700.0, -13500.0]
      distribution: normal
      sigma: 0.001745
    # Aero multipliers: the paper's +-25 % on each coefficient (its Figs. 9-11
    # adverse case; the worst-case box, uncertainty.aero_fraction) read as
    # 3 sigma; each coefficient and strap-on independent (the interference of
    # the windward and leeward sides is not the same flow).
    - parameters: ["strapons.leeward.aero.multipliers.C_SF"]
      distribution: normal
      sigma: 0.0833
    - parameters: ["strapons.leeward.aero.multipliers.C_SI"]
      distribution: normal
      sigma: 0.0833
    - parameters: ["strapons.leeward.aero.multipliers.C_YMF"]
      distribution: normal
      sigma: 0.0833
    - parameters: ["strapons.leeward.aero.multipliers.C_YMI"]
      distribution: normal
      sigma: 0.0833
    - parameters: ["strapons.leeward.aero.multipliers.C_A"]
      distribution: normal
      sigma: 0.0833
    # ---- windward strap-on (its own hardware: independent of the other one) ----
    # Springs: ASSUMPTION, precision helical compression springs, rate
    # tolerance +-5 % (3 sigma; commercial die springs are +-10 %, a flight
    # separation spring is made to the tighter class). The two springs of a
    # pair come from one lot and are matched as a set: fully correlated.
    - parameters: ["strapons.windward.springs.0.stiffness", "strapons.windward.springs.1.stiffness"]
      distribution: normal
      relative: true
      sigma: 0.0167
    - parameters: ["strapons.windward.springs.2.stiffness", "strapons.windward.springs.3.stiffness"]
      distribution: normal
      relative: true
      sigma: 0.0167
    # Compression (the stroke, 90 mm, Table 2): ASSUMPTION +-3 mm (3 sigma),
    # the preload shim and attachment tolerances; one setting per pair.
    - parameters: ["strapons.windward.springs.0.compression", "strapons.windward.springs.1.compression"]
      distribution: normal
      sigma: 0.001
    - parameters: ["strapons.windward.springs.2.compression", "strapons.windward.springs.3.compression"]
      distribution: normal
      sigma: 0.001
    # Mass: ASSUMPTION +-3 % (3 sigma) of the 2.2 t burnt-out mass (+-66 kg):
    # residual propellant and insulation char at burn-out vary motor to motor.
    - parameters: ["strapons.windward.mass"]
      distribution: normal
      relative: true
      sigma: 0.01
    # Inertias: ASSUMPTION +-5 % (3 sigma) transverse (Iyy = Izz together: a
    # body of revolution), +-10 % roll (the thin-shell estimate is rougher).
    - parameters: ["strapons.windward.inertia_B[1,1]", "strapons.windward.inertia_B[2,2]"]
      distribution: normal
      relative: true
      sigma: 0.0167
    - parameters: ["strapons.windward.inertia_B[0,0]"]
      distribution: normal
      relative: true
      sigma: 0.033
    # Axial CG offset: ASSUMPTION +-6 cm (3 sigma), where the residual
    # propellant lies. The CG moves by -d within a body whose geometry stays
    # in place: the CG's position in L by -d, every point given relative to
    # the CG (surface ends, spring points, aero reference and centres of
    # pressure) by +d; one draw, the scales give the signs.
    - parameters: ["strapons.windward.cg_L[0]", "strapons.windward.surface.x_aft", "strapons.windward.surface.x_nose",
                   "strapons.windward.springs.0.strapon_point_S[0]", "strapons.windward.springs.1.strapon_point_S[0]",
                   "strapons.windward.springs.2.strapon_point_S[0]", "strapons.windward.springs.3.strapon_point_S[0]",
                   "strapons.windward.aero.moment_reference_x", "strapons.windward.aero.free_body.nose_cp_x",
                   "strapons.windward.aero.free_body.crossflow_cp_x"]
      scales: [-1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0]
      distribution: normal
      sigma: 0.02
    # Tail-off thrust: ASSUMPTION +-20 % (3 sigma): the tail-off is the least
    # repeatable part of a solid motor's thrust trace (sliver burn-out).
    - parameters: ["strapons.windward.tail_off.axial"]
      distribution: normal
      relative: true
      sigma: 0.0667
    # Thrust misalignment: ASSUMPTION 0.3 deg (3 sigma; solid-motor nozzle
    # alignment specifications are 0.1-0.25 deg, plus the nozzle's
    # deflection under load) in the separation plane. An angle e [rad] tilts
    # the 2.7 kN tail-off: side force +2700 e [N], and about the CG, 5 m
    # ahead of the nozzle exit, yawing moment -5 * 2700 e [N m]
    # (r x F with r = -5 x_S): one draw, the scales give the loads.
    - parameters: ["strapons.windward.tail_off.side", "strapons.windward.tail_off.yawing_moment"]
      scales: [2700.0, -13500.0]
      distribution: normal
      sigma: 0.001745
    # Aero multipliers: the paper's +-25 % on each coefficient (its Figs. 9-11
    # adverse case; the worst-case box, uncertainty.aero_fraction) read as
    # 3 sigma; each coefficient and strap-on independent (the interference of
    # the windward and leeward sides is not the same flow).
    - parameters: ["strapons.windward.aero.multipliers.C_SF"]
      distribution: normal
      sigma: 0.0833
    - parameters: ["strapons.windward.aero.multipliers.C_SI"]
      distribution: normal
      sigma: 0.0833
    - parameters: ["strapons.windward.aero.multipliers.C_YMF"]
      distribution: normal
      sigma: 0.0833
    - parameters: ["strapons.windward.aero.multipliers.C_YMI"]
      distribution: normal
      sigma: 0.0833
    - parameters: ["strapons.windward.aero.multipliers.C_A"]
      distribution: normal
      sigma: 0.0833
