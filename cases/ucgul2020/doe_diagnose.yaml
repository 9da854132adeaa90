# ucgul2020 for calib diagnose: two depths at two speeds (tests 3, 5, 9 and 11 of Table 1),
# against test 11's measured forces and the four tests' furrow areas (Table 5; scatter
# assumed 10 %) in recordings_tests.csv. Run with --params-from the test-11 calibration
# (its folder or best.yaml), e.g.
#   calib diagnose cases/ucgul2020/doe_diagnose.yaml --measured cases/ucgul2020/recordings_tests.csv \
#     --params-from results/reduced/ucgul2020/ucgul2020 --held-out test9 --out out/reduced/ucgul2020_diagnose --jobs 2
# test9 is held out (and listed last, so it is the default too): test 11 is where the
# baseline was calibrated, and the only test with measured forces, so it must be fitted.
# Where the calibration cannot meet draught and vertical force together (docs/papers.md),
# this is the question: which physics the reduced model lacks.
name: ucgul2020-diagnose
case: case.yaml
conditions:
  test3: {tool.width_m: 0.508, tool.depth_m: 0.125, tool.speed_m_s: 1.25}
  test5: {tool.width_m: 0.508, tool.depth_m: 0.225, tool.speed_m_s: 1.25}
  test11: {tool.width_m: 0.508, tool.depth_m: 0.225, tool.speed_m_s: 2.778}
  test9: {tool.width_m: 0.508, tool.depth_m: 0.125, tool.speed_m_s: 2.778}
design: {kind: none}
optimiser: {kind: none}
budget: 1
