# Monte Carlo verification of the rare-failure estimate (issue 19): the paper
# problem on the designed springs (results/paper_4deg/design: upper pairs
# 559.6 kN/m, lower pairs 150 kN/m, all compressed 40 mm), with the upper
# pairs' compression weakened to 28 mm. ASSUMPTION, chosen for the test, not
# a design: at 30 mm FORM gave beta 2.71 (windward nose tip against the
# core's aft frustum at 0.89 s), about 0.22 per mm of compression, so 28 mm
# puts the windward nose-in failure near beta 2.3, a probability of about
# 1e-2, where plain sampling measures it and importance sampling can be
# checked against it.
base: ../paper_4deg.yaml
name: verification_mc_rare_weak_springs
strapons:
  leeward:
    springs:
      - {stiffness: 559612.77, compression: 0.028, core_point_C: [-1.55, 0.25, -0.5], strapon_point_S: [3.8, 0.25, 0.5], pad_radius: 0.15}
      - {stiffness: 559612.77, compression: 0.028, core_point_C: [-1.55, -0.25, -0.5], strapon_point_S: [3.8, -0.25, 0.5], pad_radius: 0.15}
      - {stiffness: 150000.0, compression: 0.04, core_point_C: [-9.35, 0.25, -0.5], strapon_point_S: [-4.0, 0.25, 0.5], pad_radius: 0.15}
      - {stiffness: 150000.0, compression: 0.04, core_point_C: [-9.35, -0.25, -0.5], strapon_point_S: [-4.0, -0.25, 0.5], pad_radius: 0.15}
  windward:
    springs:
      - {stiffness: 559612.77, compression: 0.028, core_point_C: [-1.55, 0.25, 0.5], strapon_point_S: [3.8, 0.25, -0.5], pad_radius: 0.15}
      - {stiffness: 559612.77, compression: 0.028, core_point_C: [-1.55, -0.25, 0.5], strapon_point_S: [3.8, -0.25, -0.5], pad_radius: 0.15}
      - {stiffness: 150000.0, compression: 0.04, core_point_C: [-9.35, 0.25, 0.5], strapon_point_S: [-4.0, 0.25, -0.5], pad_radius: 0.15}
      - {stiffness: 150000.0, compression: 0.04, core_point_C: [-9.35, -0.25, 0.5], strapon_point_S: [-4.0, -0.25, -0.5], pad_radius: 0.15}
