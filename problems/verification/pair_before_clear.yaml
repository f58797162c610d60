# Verdict verification (tests/physics/test_verdict.py): two strap-ons 60 deg
# apart around the core (0.1 m surface gap to the core and to each other),
# every force off but one spring on the second, whose line of action is
# tangential, towards the first strap-on. It pushes the second into the
# first while both still lie alongside the core (neither is ever clear of
# it): a pair contact before clear, which the verdict must count as a
# failure whatever analysis.pair_contact says. Not a vehicle.
base: two_body.yaml
name: verification_pair_before_clear
description: Two strap-ons pushed into each other while alongside the core.
simulation: {t_final: 1.0, n_output: 201}
forces: {springs: true}
strapons:
  second:
    mass: 2000.0
    inertia_B: [[250.0, 0.0, 0.0], [0.0, 6000.0, 0.0], [0.0, 0.0, 6000.0]]
    # azimuth 60 deg from the first strap-on (outward (0, sin 60, cos 60)), 1.1 m out:
    # the centres are 1.1 m apart, so the two 0.5 m radius surfaces are 0.1 m apart
    cg_L: [0.0, 0.952628, 0.55]
    outward_C: [0.0, 0.866025, 0.5]
    surface: {x_aft: -3.0, x_nose: 3.0, radius: 0.5}
    # 1e5 N/m over 50 mm: 125 J, about 0.35 m/s on 2 t, so the 0.1 m gap
    # closes after about 0.3 s
    springs:
      - stiffness: 100000.0
        compression: 0.05
        core_point_C: [0.0, 0.433013, 0.25]
        strapon_point_S: [0.0, -0.433013, -0.25]
        direction_C: [0.0, -0.866025, 0.5]
        pad_radius: 0.5
