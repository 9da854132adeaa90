# ucgul2020: is rolling resistance the lever that the test-11 calibration lacks?
# Over its whole e-Y box (e 0.1-0.7, Y 0.5-8 MPa) the reduced model drew 3.4-4.6 kN against
# the measured 5.50 kN (results/reduced/ucgul2020/ucgul2020_e_Y, out of reach after 9 runs).
# The case's rolling friction, 0.14 on every pair, is not from the paper: its Table 2 (as
# transcribed in paper.yaml) gives no rolling coefficient, only the model (a constant
# directional torque). In kure2021's reduced calibration rolling resistance decided the
# draught (about x3 from 0.01 to 0.21), and coarser spheres than the soil's (here 30-60 mm,
# the paper's 15-30 mm) are what rolling resistance stands in for. So: test 11 at the
# search's best point (--params-from the calibration) with rolling friction 0.3 on every
# pair, one seed, against that point's 4367 N (seed 1) and 4419 N (seed 1001) at 0.14.
#   calib run cases/ucgul2020/doe_rolling.yaml --out out/reduced/ucgul2020_rolling --jobs 1 \
#     --params-from results/reduced/ucgul2020/ucgul2020_e_Y --mirror results/reduced/ucgul2020/ucgul2020_rolling
# (rolling friction enters the pour, so it settles a bed of its own: about 25 min, then a
# pass of about 20 min on one core)
name: ucgul2020-rolling
case: case.yaml
conditions:
  test11_mu_r_030: {tool.width_m: 0.508, tool.depth_m: 0.225, tool.speed_m_s: 2.778, rolling_resistance: 0.3}
targets:
  - {measure: draught_N, condition: test11_mu_r_030, mean: 5500, sd: 330, n: 3}
  - {measure: vertical_N, condition: test11_mu_r_030, mean: -1120, sd: 280, n: 3}
  - {measure: furrow_area_mm2, condition: test11_mu_r_030, mean: 76487, sd: 7649, n: 3}
design:
  kind: table
  table:
    - {}
optimiser: {kind: none, replicates: 1}
budget: 1
