# Biswas & Krishnan (AIAA 1995): strap-on separation at 4 deg angle of attack.
# Table 2 gives the environment, the springs and the thrust loads; Table 1 the
# zero-gap aerodynamic test data. Every other number is an ASSUMPTION, marked
# as such with its source or reasoning. SI units; angles
# in degrees only where the key ends in _deg.
#
# Axes: x forward along the core axis, z down in the pitch plane (positive
# angle of attack means the air comes from +z), y completes the right-handed
# set. At t = 0 every body frame coincides with L. The windward strap-on sits
# at +z (the side the flow comes from), the leeward one at -z.
name: paper_4deg
description: >-
  Nominal separation of a leeward and a windward strap-on at 4 deg incidence,
  Mach 2.1, q = 30 kPa (paper Table 2, Figs. 6-8).

simulation:
  t_final: 1.5              # [s] by then both strap-ons have fallen aft of the core base
  n_output: 301             # output grid, 5 ms
  integrator: cvodes
  rtol: 1.0e-10
  atol: 1.0e-10
  contact_smoothing: 1.0e-4 # [m] softplus width of the spring end of stroke (energy error 4e-6)
  clearance_stations: 41    # points along each strap-on axis (0.25 m apart)

environment:
  dynamic_pressure: 30000.0 # [Pa] Table 2. NOTE: Mach 2.1 at 14 km in the 1976
                            # standard atmosphere gives ~44 kPa; the paper's q is kept.
  mach: 2.1                 # Table 2
  speed_of_sound: 295.07    # [m/s] ASSUMPTION: 1976 standard atmosphere at 14 km
  angle_of_attack_deg: 4.0  # Table 2
  sideslip_deg: 0.0         # vehicle sideslip: the paper's study is in the pitch plane
  # ASSUMPTION: gravity at 14 km (9.76 m/s^2) with the vehicle pitched 60 deg
  # above the horizon, wings level: g_L = 9.76 * (-sin 60, 0, cos 60). Uniform
  # gravity accelerates all bodies alike, but it turns each strap-on's velocity
  # relative to the air (~0.45 deg/s) and so its incidence: it stays on.
  gravity_L: [-8.452, 0.0, 4.880]

# ASSUMPTION: W0 = 0. The paper gives no vehicle rates at separation; a
# controlled vehicle is near zero. Dispersions belong in Monte Carlo.
stack_rates_deg_s: [0.0, 0.0, 0.0]

forces: {springs: true, thrust: true, aero: true, gravity: true}

analysis:
  # The hazard metric (sepcasadi/runtime/hazard.py) is each strap-on's minimum
  # clearance from the end of its spring stroke until it is clear: its nose
  # tip clear_distance aft of the core's aft face (the nozzle exit plane).
  # ASSUMPTION: 0.5 m (half a strap-on diameter). Once its nose is aft of the
  # core's nozzle the whole strap-on is, and it falls further aft (the core
  # accelerates at ~20 m/s^2 on 364 kN, the strap-on is decelerated by drag),
  # so it cannot re-contact the core; the 0.5 m only keeps the end of the
  # interval from sitting exactly on the nozzle exit plane, where the
  # clearance is the nose-to-nozzle-rim distance.
  clear_distance: 0.5
  # Optional keep-out cone of the core's plume (reported, not a collision);
  # off here: the core fires during separation, so the strap-ons, which sit
  # beside its nozzle, necessarily fall through its plume. To report it:
  # plume: {half_angle_deg: 30.0, length: 10.0}
  # window: NOT the hazard metric; a fixed window for the gap build-up of the
  # paper's Figs. 6 and 9 (the heuristic's sensitivities and, until it is
  # re-based on the hazard metric, the worst-case search). The springs release
  # the strap-ons by t = 0.05 s; over 0.5-0.85 s they still lie alongside the
  # core (their noses pass the core's aft face at about 0.9 s).
  window: [0.5, 0.85]

core:
  # ASSUMPTION (ASLV public data: 23.5 m long, 1 m core): 40 t at lift-off, two strap-ons
  # of ~10.8 t each (8.6 t propellant + ~2.2 t inert) => core at separation
  # 40 - 2 * 10.8 = 18.4 t, its loaded first stage (~10.8 t, it ignites at
  # strap-on burn-out) in the lowest 10 m, the other 7.6 t above it.
  mass: 18400.0
  # Two-segment slender-rod estimate: 10.8 t over 0-10 m above the base
  # (centroid 5 m), 7.6 t over 10-23.5 m (centroid 16.75 m) => CG 9.85 m above
  # the base; Iyy = Izz = 10.8e3 (10^2/12 + 4.85^2) + 7.6e3 (13.5^2/12 +
  # 6.90^2) = 8.2e5 kg m^2; Ixx ~ 0.6 m r^2 = 2760 (propellant annulus).
  inertia_B:
    - [2760.0, 0.0, 0.0]
    - [0.0, 8.2e5, 0.0]
    - [0.0, 0.0, 8.2e5]
  cg_L: [0.0, 0.0, 0.0]       # the stack reference point is the core CG
  surface:
    # 23.5 m long overall (nozzle exit to nose tip), 1 m diameter (ASLV public
    # data); CG 9.85 m above the nozzle exit plane (estimate above).
    x_aft: -9.85
    x_nose: 13.65
    radius: 0.5
    nose_length: 2.5          # ASSUMPTION: heat-shield ogive approximated as a cone
    # ASSUMPTION: the core's first stage (an SLV-3 first stage) has a nozzle
    # protruding 0.5 m below its base with an exit radius of 0.32 m: a solid
    # motor of this class has a throat of ~0.2 m diameter and an area ratio of
    # ~10 (exit diameter 0.63 m), its divergent cone partly submerged in the
    # case. The aft frustum from the base corner (radius 0.5) to the nozzle
    # rim (0.32) is the envelope of base and nozzle: exact at both rings
    # (where a strap-on nose can touch), conservative in the recess between.
    aft_length: 0.5
    aft_radius: 0.32
  thrust:
    # Table 2: core thrust (vac) at separation, on the axis. The paper gives
    # vacuum values only; at 14 km (14 kPa ambient) the delivered thrust is a
    # few % lower, which would slow the core's forward run (conservative).
    force_B: [364000.0, 0.0, 0.0]
    moment_B: [0.0, 0.0, 0.0]
  # ASSUMPTION: no aerodynamic loads on the core (the paper models only the
  # strap-ons'; the core's normal force at 4 deg, ~3 kN, is balanced by its
  # control system, which this model does not include).

strapons:
  leeward:
    # ASSUMPTION: burnt-out SLV-3 first stage, 10.8 t - 8.6 t propellant =
    # 2.2 t inert (residual propellant would add to it), 10 m long, 1 m diameter.
    mass: 2200.0
    # Thin cylindrical shell: Ixx = 0.9 m r^2 = 495 (nozzle and closures near
    # the axis), Iyy = Izz = m (r^2/2 + L^2/12) = 18600 kg m^2.
    inertia_B:
      - [495.0, 0.0, 0.0]
      - [0.0, 18600.0, 0.0]
      - [0.0, 0.0, 18600.0]
    # ASSUMPTION: bases of core and strap-on at one station; strap-on CG 4.5 m
    # above its base (nozzle mass aft) => x = -9.85 + 4.5 = -5.35 m. Lateral
    # offset = core radius + strap-on radius + 0.10 m initial surface gap.
    cg_L: [-5.35, 0.0, -1.1]
    outward_C: [0.0, 0.0, -1.0]
    # 10 m long overall (nozzle exit to nose tip), 1 m diameter (SLV-3 first
    # stage: public ASLV data). ASSUMPTION: a 1.5 m nose cone; a nozzle like the
    # core's (same motor class): 0.5 m below the base, exit radius 0.32 m,
    # modelled by the aft frustum from base corner to nozzle rim (see core).
    surface: {x_aft: -4.5, x_nose: 5.5, radius: 0.5, nose_length: 1.5, aft_length: 0.5, aft_radius: 0.32}
    # Table 2, "Force and moments due to tail-off thrust": axial 2.7 kN, side
    # -0.391 kN (towards the core), yawing moment 1.329 kN m (nose opening),
    # held constant over the run (the paper gives no tail-off history).
    tail_off: {axial: 2700.0, side: -391.0, yawing_moment: 1329.0}
    springs:
      # Table 2: two lower springs 788 kN/m, two upper 516 kN/m, all 90 mm.
      # ASSUMPTION on stations: upper pair 3.8 m forward of the strap-on CG
      # (just aft of its nose cone), lower pair 4.0 m aft (above the nozzle),
      # each pair 0.25 m either side of the separation plane, pressing on the
      # strap-on at the level of its facing generator line (z = +-0.5: 6 cm
      # off the curved surface at y = +-0.25; only the moment arms matter).
      # Core points: the strap-on points' stations, x = -5.35 + 3.8 = -1.55 m
      # and -5.35 - 4.0 = -9.35 m. ASSUMPTION: each spring tip presses on a
      # pad of 0.15 m radius (pad_radius): a strap-on that has
      # slipped further sideways is out of reach of its springs.
      - {stiffness: 516000.0, compression: 0.09, core_point_C: [-1.55, 0.25, -0.5], strapon_point_S: [3.8, 0.25, 0.5], pad_radius: 0.15}
      - {stiffness: 516000.0, compression: 0.09, core_point_C: [-1.55, -0.25, -0.5], strapon_point_S: [3.8, -0.25, 0.5], pad_radius: 0.15}
      - {stiffness: 788000.0, compression: 0.09, core_point_C: [-9.35, 0.25, -0.5], strapon_point_S: [-4.0, 0.25, 0.5], pad_radius: 0.15}
      - {stiffness: 788000.0, compression: 0.09, core_point_C: [-9.35, -0.25, -0.5], strapon_point_S: [-4.0, -0.25, 0.5], pad_radius: 0.15}
    aero: &aero_common
      reference_area: 0.7854      # [m^2] ASSUMPTION: strap-on cross-section (1 m diameter)
      reference_length: 1.0       # [m] ASSUMPTION: strap-on diameter
      # ASSUMPTION: the paper does not say about which point Table 1's yawing
      # moments are taken; the strap-on CG. Change it here (the force-moment
      # transfer is in the model) if a source gives another station.
      moment_reference_x: 0.0
      # FREE-BODY READING: inferred (two-column). Why, sentence by sentence:
      # The paper, on its Fig. 2: "The windward and leeward strap-ons have their
      # gas-tank attachments in opposite directions (Fig. 2). So the separated
      # strap-ons (without core) were tested in the same wind-tunnel for the
      # leeward and the windward configuration." Different leeward and windward
      # free bodies are therefore the paper's premise, not an anomaly.
      # Its free-body fits (Figs. 3-4, linear in sideslip) are not printed, and
      # no public source we found gives them, so there are two readings of them,
      # both consistent with the printed data:
      # - inferred (this file): the linear free body of each strap-on that makes
      #   the paper's model reproduce both Table 1 columns, 1.2 deg (the
      #   calibration of the interference) and 4 deg (the paper's Fig. 5
      #   comparison). With the interference calibrated on the 1.2 deg column
      #   that is the slope through the two columns' averages (form
      #   two_column_fit): leeward C_S +0.10/rad, C_YM -1.69/rad; windward
      #   C_S -0.41/rad, C_YM +7.62/rad, per rad of each strap-on's own beta
      #   (+ when the cross-flow blows it towards the core). It is the best
      #   stand-in for the unprinted figures, but it uses the 4 deg column, so
      #   that column is no longer an independent check of the model: the
      #   Table 1 check and fig05 mark it "fitted".
      # - estimate (problems/paper_4deg_estimate.yaml): the finless geometric
      #   estimate (slender-body nose + Allen & Perkins cross-flow). It misses
      #   the 4 deg windward C_YM by 0.82 (-0.044 against 0.772).
      # Both verdicts are reported side by side (results/README.md); the
      # critical-slope study gives the free-body slope at which the verdict
      # changes between them.
      # ASSUMPTION intercept 0 (C_SF(0) = C_YMF(0) = 0): a body of revolution
      # carries no side force or yawing moment at zero sideslip, and the
      # attachments' offset is unmeasured. Table 1 cannot fix it: it has no
      # zero-incidence column, and any intercept reproduces both columns
      # exactly (the calibrated interference absorbs it); the intercept only
      # decides how much of the zero-gap load decays as the gap opens.
      # Consequence, kept and not tuned away: the leeward free-body side force
      # at 4 deg is -0.007 (towards the core), where the paper calls it
      # favourable; its slope (+0.10/rad) lies within the Table 1 scatter of
      # zero (standard error 0.33/rad, see dispersions), so the data cannot
      # decide its sign.
      # ASSUMPTION fitted_range_deg +-12: the paper, "This linear fit allows us
      # to extrapolate these aerodynamic coefficients beyond the wind-tunnel
      # testing range (up to a sideslip angle of 12 deg)". Beyond it this
      # package's large-angle join continues the fit along the slender-body
      # shape plus the cross-flow term (sepcasadi/model/aero/free_body.py);
      # `heuristic`'s assumption ledger shows the join at the edge of the test
      # data (the 1.2-4 deg span) instead.
      free_body:
        form: two_column_fit
        source: >-
          inferred: slopes through Table 1's 1.2 and 4 deg columns (interference
          calibrated at 1.2 deg), zero intercept, linear to 12 deg (the paper)
        two_column_fit:
          intercept: {C_S: 0.0, C_YM: 0.0}
          fitted_range_deg: [-12.0, 12.0]
        # The estimate's geometry entry stays: it gives the cross-flow term of
        # the large-angle join and the default rate damping.
        estimate:
          nose_shape: cone
          crossflow_drag: 1.2     # subcritical circular cylinder in cross-flow
      calibration_incidence_deg: 1.2   # paper: the 1.2 deg column fixes the interference
      # Table 1 (leeward), as printed: two values each for the Top and Bottom rows.
      # The 4 deg column is the paper's check of the model (Fig. 5); the
      # inferred reading fits it (see FREE-BODY READING), so here it is no check.
      tests:
        - incidence_deg: 1.2
          C_S: {top: [0.24, 0.27], bottom: [0.27, 0.31]}
          C_YM: {top: [0.36, 0.37], bottom: [0.40, 0.33]}
        - incidence_deg: 4.0
          C_S: {top: [0.26, 0.26], bottom: [0.26, 0.29]}
          C_YM: {top: [0.49, 0.45], bottom: [0.45, 0.40]}
      # ASSUMPTION: the paper's linear free body is claimed to 12 deg of
      # sideslip and no further (its text, above); beyond, the large-angle join
      # is this package's, so runs that go beyond 12 deg carry a warning.
      beta_max_deg: 12.0
      # ASSUMPTION: interference (bow-shock impingement and channel flow
      # between the bodies) decays over one strap-on diameter of opened gap.
      interference: {law: exponential, decay_length: 1.0}
      # ASSUMPTION: no axial data are printed. C_A ~ 0.5 for a cone-cylinder
      # with a burnt-out base at Mach 2 (forebody wave drag + base drag); no
      # gap dependence is assumed (zero-gap value = free value).
      axial: {C_A_zero_gap: 0.5, C_A_free: 0.5, decay_length: 5.0}
      # Rate damping: C_mq from the same slender-body estimate (quasi-steady
      # local incidence at the nose centre of pressure, C_mq = -2 C_Na (x/l)^2,
      # about -81/rad here: nose CP 4.5 m ahead of the CG); the paper gives
      # none. At 5 deg/s it adds 0.03 deg of local incidence at the nose; it
      # matters only once a strap-on turns fast, and it is the physical sign.
      damping: {C_mq: null}
  windward:
    mass: 2200.0
    inertia_B:
      - [495.0, 0.0, 0.0]
      - [0.0, 18600.0, 0.0]
      - [0.0, 0.0, 18600.0]
    cg_L: [-5.35, 0.0, 1.1]       # mirror image of the leeward strap-on
    outward_C: [0.0, 0.0, 1.0]
    surface: {x_aft: -4.5, x_nose: 5.5, radius: 0.5, nose_length: 1.5, aft_length: 0.5, aft_radius: 0.32}
    tail_off: {axial: 2700.0, side: -391.0, yawing_moment: 1329.0}
    springs:
      - {stiffness: 516000.0, compression: 0.09, core_point_C: [-1.55, 0.25, 0.5], strapon_point_S: [3.8, 0.25, -0.5], pad_radius: 0.15}
      - {stiffness: 516000.0, compression: 0.09, core_point_C: [-1.55, -0.25, 0.5], strapon_point_S: [3.8, -0.25, -0.5], pad_radius: 0.15}
      - {stiffness: 788000.0, compression: 0.09, core_point_C: [-9.35, 0.25, 0.5], strapon_point_S: [-4.0, 0.25, -0.5], pad_radius: 0.15}
      - {stiffness: 788000.0, compression: 0.09, core_point_C: [-9.35, -0.25, 0.5], strapon_point_S: [-4.0, -0.25, -0.5], pad_radius: 0.15}
    aero:
      <<: *aero_common
      # Table 1 (windward), as printed.
      tests:
        - incidence_deg: 1.2
          C_S: {top: [0.25, 0.25], bottom: [0.23, 0.24]}
          C_YM: {top: [0.40, 0.26], bottom: [0.49, 0.45]}
        - incidence_deg: 4.0
          C_S: {top: [0.20, 0.18], bottom: [0.25, 0.26]}
          C_YM: {top: [0.73, 0.59], bottom: [0.93, 0.84]}

# Monte Carlo (`sepcasadi monte-carlo`, sepcasadi/studies/monte_carlo.py).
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
    # Cross-flow term of the large-angle join (beyond 12 deg of sideslip):
    # one analytic estimate for two identical bodies, so its error is common
    # to both. ASSUMPTION +-20 % (3 sigma; Allen & Perkins' C_dc and eta are
    # empirical).
    - parameters: ["strapons.leeward.aero.free_body.crossflow_coefficient",
                   "strapons.windward.aero.free_body.crossflow_coefficient"]
      distribution: normal
      relative: true
      sigma: 0.0667
    # Free-body slopes of the inferred reading [1/rad], each strap-on its own
    # test: sigma = the standard error of the slope through the two Table 1
    # columns from the scatter of their four printed values each,
    # sqrt(s_1.2^2/4 + s_4^2/4) / (2.8 deg in rad) (s: sample standard
    # deviation), a number of the data, not an assumption. The interference
    # stays calibrated on the 1.2 deg column for every sample.
    - parameters: ["strapons.leeward.aero.free_body.C_S.slope"]
      distribution: normal
      sigma: 0.33
    - parameters: ["strapons.leeward.aero.free_body.C_YM.slope"]
      distribution: normal
      sigma: 0.48
    - parameters: ["strapons.windward.aero.free_body.C_S.slope"]
      distribution: normal
      sigma: 0.41
    - parameters: ["strapons.windward.aero.free_body.C_YM.slope"]
      distribution: normal
      sigma: 1.82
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
    # the CG (surface ends, spring points, aero reference and the cross-flow
    # centre of pressure) by +d; one draw, the scales give the signs.
    - parameters: ["strapons.leeward.cg_L[0]", "strapons.leeward.surface.x_aft", "strapons.leeward.surface.x_nose",
                   "strapons.leeward.springs.0.strapon_point_S[0]", "strapons.leeward.springs.1.strapon_point_S[0]",
                   "strapons.leeward.springs.2.strapon_point_S[0]", "strapons.leeward.springs.3.strapon_point_S[0]",
                   "strapons.leeward.aero.moment_reference_x",
                   "strapons.leeward.aero.free_body.crossflow_cp_x"]
      scales: [-1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0]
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
    # the CG (surface ends, spring points, aero reference and the cross-flow
    # centre of pressure) by +d; one draw, the scales give the signs.
    - parameters: ["strapons.windward.cg_L[0]", "strapons.windward.surface.x_aft", "strapons.windward.surface.x_nose",
                   "strapons.windward.springs.0.strapon_point_S[0]", "strapons.windward.springs.1.strapon_point_S[0]",
                   "strapons.windward.springs.2.strapon_point_S[0]", "strapons.windward.springs.3.strapon_point_S[0]",
                   "strapons.windward.aero.moment_reference_x",
                   "strapons.windward.aero.free_body.crossflow_cp_x"]
      scales: [-1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0]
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

# The spring design study (sepcasadi design; sepcasadi/studies/design.py).
design:
  # Least total stored spring energy (sum k delta^2 / 2 over the 8 springs),
  # the usual sizing criterion of a spring separation system: the energy is
  # what the springs' mass and the attachment loads scale with.
  objective: energy
  variables:
    # Three variables, both strap-ons alike (they share a design: the same
    # springs are fitted on either side of the vehicle). The upper/lower
    # split of stiffness sets the tip-off rate that counters the yawing
    # moment. Bounds: 0.2-3 times the paper's 516 / 788 kN/m, a range a
    # helical or disc-spring stack of the same envelope covers.
    - name: upper_stiffness        # the paper: 516 kN/m
      parameters: ["strapons.*.springs.[01].stiffness"]
      low: 1.0e5
      high: 1.6e6
    - name: lower_stiffness        # the paper: 788 kN/m
      parameters: ["strapons.*.springs.[23].stiffness"]
      low: 1.5e5
      high: 2.4e6
    # Compression = stroke of every spring (the paper: 90 mm). 40-150 mm:
    # below 40 mm the release lasts too little to act as a separation
    # push; above 150 mm the stroke exceeds the pad geometry's 0.15 m
    # radius scale and the spring housing the 0.10 m initial gap allows
    # (the spring stands in a pocket of the core).
    - name: compression
      parameters: ["strapons.*.springs.*.compression"]
      low: 0.04
      high: 0.15
    # Stations can be designed too (not here: the paper fixes them, and each
    # variable costs a forward sensitivity per NLP iteration). A shift variable
    # moves a pair along the axis, both ends together, from the stations
    # above; e.g. the upper pair within the cylinder between the nose cone
    # (shoulder at +4.0 m) and 1 m aft of its station:
    # - name: upper_station
    #   shift: true
    #   parameters: ["strapons.*.springs.[01].strapon_point_S.0",
    #                "strapons.*.springs.[01].core_point_C.0"]
    #   low: -1.0
    #   high: 0.2
  requirements:
    # ASSUMPTION: 5 cm. The surfaces are ideal solids of revolution (no
    # fairings, cable tunnels or attachment fittings: a few cm) and the
    # bodies rigid (bending of a 10 m strap-on at release: ~1 cm); 5 cm is
    # half the initial gap of 0.10 m.
    min_clearance_m: 0.05
    # ASSUMPTION: 150 kN per spring, about twice the paper's largest spring
    # force (788 kN/m x 90 mm = 71 kN): what the hard points that carry
    # the springs are taken to bear (no structural data in the paper).
    peak_spring_force: 1.5e5
    # Tip-off rate (|rate of the opening angle| at the end of the spring
    # stroke, sepcasadi/problem/design.py): no limit here, the paper gives
    # none; the summary reports each design's. To require one, e.g.
    # max_tipoff_rate_deg_s: 2.0
  robust: true           # over the uncertainty box (the 25 % aero box)
  max_scenarios: 8
  # Trade curve: least energy against required margin, 0-15 cm.
  trade_margins_m: [0.0, 0.05, 0.1, 0.15]
