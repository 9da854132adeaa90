# katinas2025 step 1: calibrate sand-sand static friction and rolling resistance on the
# angle of repose, 29.73 +- 0.18 deg (the paper's calibrated values: 0.7 and 0.14).
name: katinas2025-aor
case: aor.yaml
parameters:
  mu_s: {bounds: [0.4, 0.9], start: 0.7, step: 0.1}
  mu_r: {bounds: [0.05, 0.5], start: 0.14, step: 0.05}
conditions:
  lift: {}
targets:
  # Declared only when the 90 % interval of (verified mean - 29.73) lies within +-1.0 deg
  # (an equivalence test). Not +-0.5: at this scale (8 mm spheres, 12 diameters across
  # the cylinder) one pour scatters by ~1.7 deg, so +-0.5 would need ~50 verification
  # pours (about 5 h); +-1.0 needs about 8-16. The paper-scale case (aor_paper.yaml,
  # 5 mm) is the one to hold to the lab's 0.18 deg.
  - {measure: angle_deg, condition: lift, mean: 29.73, sd: 0.18, n: 5, tolerance: 1.0}
design: {kind: lhs, runs: 6, seed: 0}
optimiser: {kind: surrogate, replicates: 1, verify_replicates: 4, max_verify_replicates: 16, seed: 0}
# 60: at about 1.5 deg a pour, 40 runs were too few to declare within ±1.0 deg; the flow was
# resumed with --budget 60 on 2026-12-17 and declared after 30 (docs/papers.md)
budget: 60
tolerance: 2.0
jobs: 2
