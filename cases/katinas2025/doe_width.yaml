# katinas2025: is the 0.2 m wide sand bin confining the ripper? One pass of the original
# element in a bin twice as wide (0.4 m; walls 0.19 m from the holder instead of 0.09 m) and
# 0.8 m long, with the same bed depth (the count scales with the floor area) and the
# parameters from the angle of repose. Compare with Org in doe_sandbin.yaml (seed 1).
# Measured (2026-12-18) with the 12 mm spheres sandbin.yaml then had, at 34,400 of them:
# -3.6 %. With today's 8 mm spheres the same bed depth takes 116,000 (43,500 x 0.32 / 0.12 m2
# of floor), about 2.7 times a 14-element pass's cost.
name: katinas2025-width
case: sandbin.yaml
conditions:
  Org_w04: {tool.element: Org, bin.width_m: 0.4, bin.length_m: 0.8, particles.count: 116000}
targets:
  - {measure: draught_N, condition: Org_w04, mean: 42.4, sd: 2.009, n: 3}
  - {measure: energy_J, condition: Org_w04, mean: 8.89, sd: 0.421, n: 3}
design:
  kind: table
  table:
    - {}
optimiser: {kind: none, replicates: 1}
budget: 1
