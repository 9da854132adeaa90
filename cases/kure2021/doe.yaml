# kure2021: calibrate Young's modulus, rolling resistance and sand-tool friction on wing 0
# against the measured 57.3 +- 2.9 N, then validate on wings 1-3 (Table 4).
# make kure2021 (reduced scale) or make kure2021 SCALE=smoke (CI).
name: kure2021
case: case.yaml
parameters:
  E: {bounds: [1.5e6, 8.0e6], scale: log, start: 8.0e6, step: 2.0e6}
  rolling_resistance: {bounds: [0.0, 0.25], start: 0.15, step: 0.02}   # all pairs; 0 = off
  mu_tool: {bounds: [0.3, 0.5], start: 0.5, step: 0.1}
conditions:
  wing0: {tool.wing: 0}
targets:
  - {measure: draught_N, condition: wing0, mean: 57.3, sd: 2.9, n: 3}
design: {kind: lhs, runs: 6, seed: 1}
# E barely moves calib's draught (Table 3 replay: E 8 -> 2 MPa +0.0 +- 3.2 %, rolling off;
# the design: 84 N at E 2.0 MPa and 82 N at 5.5 MPa with similar rolling), but the time step
# shrinks as 1/sqrt(E): a pass at 8 MPa costs 2.3 times one at 1.5 MPa. Among the near-best
# points the search runs and verifies the cheapest (docs/doe.md, "What a run costs").
# The calibrated point is trusted after at least 5 fresh seeds.
optimiser: {kind: surrogate, replicates: 1, verify_replicates: 5, seed: 0, settings: {cost_loss_slack: 0.1}}
budget: 24
tolerance: 2.0
jobs: 2
validation:
  conditions:
    wing1: {tool.wing: 1}
    wing2: {tool.wing: 2}
    wing3: {tool.wing: 3}
  targets:
    - {measure: draught_N, condition: wing1, mean: 60.2, sd: 2.4, n: 3}
    - {measure: draught_N, condition: wing2, mean: 49.7, sd: 1.6, n: 3}
    - {measure: draught_N, condition: wing3, mean: 57.1, sd: 1.8, n: 3}
  replicates: 3
