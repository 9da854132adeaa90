# katinas2025 step 1b: fresh pours at the calibrated point, run with --params-from the
# angle-of-repose campaign (results/reduced/katinas2025/katinas2025_aor). Its declaration
# rests on 15 verification pours, 29.88 +- 1.09 deg (sd), whose 90 % interval (+-0.50 deg, Student's t)
# is too wide to hold the mean to the issue's +-0.5 deg; 15 more pours (seeds 1-15, none of
# which ran at this point) make 30, about +-0.33 deg. Nothing is fitted here.
name: katinas2025-aor-check
case: aor.yaml
conditions:
  lift: {}
targets:
  - {measure: angle_deg, condition: lift, mean: 29.73, sd: 0.18, n: 5, tolerance: 0.5}
design:
  kind: table
  table:
    - {}
optimiser: {kind: none, replicates: 15}
budget: 15
jobs: 2
