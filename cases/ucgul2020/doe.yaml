# ucgul2020: calibrate the hysteretic-spring yield strength Y and the rolling friction on test 11
# (508 mm, 0.225 m, 2.778 m/s) against its measured draught, then predict tests 1-10 (Table 1),
# test 11's vertical force and every test's furrow area (Table 5; scatter assumed 10 %: none is
# printed). Measured test 11: total 5.609 kN; draught ~5.50 kN and vertical ~1.12 kN downward
# (derived from Table 4's E_d and E_v; Fz is +z up, so the target is negative). The draught
# scatter 6 % is within the measured CVs (0.6-14.6 %), the vertical 25 % (16.5-55.8 %).
# Why these two (2026-12-24; docs/papers.md):
# - the paper's own pair, restitution and Y (doe_e_Y.yaml, results/reduced/ucgul2020/ucgul2020_e_Y),
#   ended out of reach: over e 0.1-0.7 and Y 0.5-8 MPa the reduced model drew 3.4-4.6 kN (its
#   design runs: 4242 N at e 0.12 and Y 3.07 MPa, 3954 N at e 0.64 and Y 2.61 MPa);
# - the case's rolling friction, 0.14, is not the paper's (Table 2 gives none), and at 0.3 test 11
#   drew 5105 N where 0.14 drew 4367 N (doe_rolling.yaml, seed 1, e 0.416, Y 7.89 MPa): rolling
#   resistance is what coarser spheres than the soil's (30-60 mm against 15-30 mm) stand in for.
# Restitution stays at the paper's calibrated 0.3 (the case's). The vertical force is predicted,
# not fitted: at no point so far did it reach the measured -1.12 kN with the draught within
# 15 % (-0.02 to -0.97 kN), and at rolling 0.3 it fell to -0.23 kN; fitted, it would only hold
# the draught back. The rolling friction is searched at pass level: every point starts from the
# bed poured at the case's 0.14 (1534-1544 kg/m3, the paper's 1530), as a lab's bed does not
# depend on the model's parameters.
name: ucgul2020-y-rolling
case: case.yaml
parameters:
  Y: {bounds: [5.0e5, 8.0e6], scale: log, start: 2.0e6, step: 1.0e6}
  rolling_resistance: {bounds: [0.1, 0.5], start: 0.14, step: 0.1}
conditions:
  test11: {tool.width_m: 0.508, tool.depth_m: 0.225, tool.speed_m_s: 2.778}
targets:
  - {measure: draught_N, condition: test11, mean: 5500, sd: 330, n: 3}
design: {kind: lhs, runs: 5, seed: 0}
# a stiffer spring (higher Y) shortens the time step: among the near-best points the search
# runs and verifies the cheapest (docs/doe.md, "What a run costs").
optimiser: {kind: surrogate, replicates: 1, verify_replicates: 2, seed: 0, settings: {cost_loss_slack: 0.1}}
budget: 16
tolerance: 2.0
jobs: 2
validation:
  conditions:
    test1: {tool.width_m: 0.355, tool.depth_m: 0.175, tool.speed_m_s: 1.25}
    test2: {tool.width_m: 0.457, tool.depth_m: 0.175, tool.speed_m_s: 1.25}
    test3: {tool.width_m: 0.508, tool.depth_m: 0.125, tool.speed_m_s: 1.25}
    test4: {tool.width_m: 0.508, tool.depth_m: 0.175, tool.speed_m_s: 1.25}
    test5: {tool.width_m: 0.508, tool.depth_m: 0.225, tool.speed_m_s: 1.25}
    test6: {tool.width_m: 0.508, tool.depth_m: 0.125, tool.speed_m_s: 2.083}
    test7: {tool.width_m: 0.508, tool.depth_m: 0.175, tool.speed_m_s: 2.083}
    test8: {tool.width_m: 0.508, tool.depth_m: 0.225, tool.speed_m_s: 2.083}
    test9: {tool.width_m: 0.508, tool.depth_m: 0.125, tool.speed_m_s: 2.778}
    test10: {tool.width_m: 0.508, tool.depth_m: 0.175, tool.speed_m_s: 2.778}
  targets:
    - {measure: vertical_N, condition: test11, mean: -1120, sd: 280, n: 3}
    - {measure: furrow_area_mm2, condition: test11, mean: 76487, sd: 7649, n: 3}
    - {measure: furrow_area_mm2, condition: test1, mean: 61253, sd: 6125, n: 3}
    - {measure: furrow_area_mm2, condition: test2, mean: 59002, sd: 5900, n: 3}
    - {measure: furrow_area_mm2, condition: test3, mean: 36932, sd: 3693, n: 3}
    - {measure: furrow_area_mm2, condition: test4, mean: 57125, sd: 5712, n: 3}
    - {measure: furrow_area_mm2, condition: test5, mean: 69079, sd: 6908, n: 3}
    - {measure: furrow_area_mm2, condition: test6, mean: 45737, sd: 4574, n: 3}
    - {measure: furrow_area_mm2, condition: test7, mean: 62179, sd: 6218, n: 3}
    - {measure: furrow_area_mm2, condition: test8, mean: 71482, sd: 7148, n: 3}
    - {measure: furrow_area_mm2, condition: test9, mean: 46464, sd: 4646, n: 3}
    - {measure: furrow_area_mm2, condition: test10, mean: 66362, sd: 6636, n: 3}
  replicates: 1
