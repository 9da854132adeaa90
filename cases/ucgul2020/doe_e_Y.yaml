# ucgul2020, the first calibration with the tool's depth from its path (2026-12-24): restitution
# and yield strength, the paper's two, at the case's rolling friction 0.14. It ended out of reach
# after 9 runs (over the whole box 3.4-4.6 kN against the measured 5.50 kN) and ran 2 of its 11
# validation runs; its store is results/reduced/ucgul2020/ucgul2020_e_Y (resume it with
#   calib run cases/ucgul2020/doe_e_Y.yaml --out out/reduced/ucgul2020_e_Y --jobs 1 \
#     --mirror results/reduced/ucgul2020/ucgul2020_e_Y --mirror-beds).
# doe.yaml replaced it: it searches the yield strength and the rolling friction (doe_rolling.yaml).
# The campaign's name stays ucgul2020, the name its store holds.
# What it did: calibrate soil-soil restitution and the hysteretic-spring yield strength on
# test 11 (508 mm, 0.225 m, 2.778 m/s) against the measured forces, then predict tests 1-10
# (Table 1) and their furrow areas (Table 5; scatter assumed 10 %: none is printed).
# Measured test 11: total 5.609 kN; draught ~5.50 kN and vertical ~1.12 kN downward
# (derived from Table 4's E_d and E_v; Fz is +z up, so the target is negative). The
# draught scatter 6 % is within the measured CVs (0.6-14.6 %), the vertical 25 % (16.5-55.8 %).
# Y's box reaches 8 MPa, twice the paper's 4: the case's flatter body (case.yaml) draws 14 %
# less at the paper's values, and the paper's own draught rose 12 % from 0.5 to 4 MPa.
name: ucgul2020
case: case.yaml
parameters:
  e: {bounds: [0.1, 0.7], start: 0.1, step: 0.2}
  Y: {bounds: [5.0e5, 8.0e6], scale: log, start: 2.0e6, step: 1.0e6}
conditions:
  test11: {tool.width_m: 0.508, tool.depth_m: 0.225, tool.speed_m_s: 2.778}
targets:
  - {measure: draught_N, condition: test11, mean: 5500, sd: 330, n: 3}
  - {measure: vertical_N, condition: test11, mean: -1120, sd: 280, n: 3}
design: {kind: lhs, runs: 5, seed: 0}
# e moves the draught less than Y does (the design runs: 4242 N at e 0.12 and Y 3.07 MPa,
# 3954 N at e 0.64 and Y 2.61 MPa), but below e 0.3 its stiff unloading spring shortens the time step in proportion to e (3-fold at
# e 0.1): among the near-best points the search runs and verifies the cheapest
# (docs/doe.md, "What a run costs").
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
