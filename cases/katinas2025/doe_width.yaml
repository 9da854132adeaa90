# katinas2025: is the 0.2 m wide sand bin confining the ripper? One pass of the original
# element in a bin twice as wide (0.4 m; walls 0.19 m from the holder instead of 0.09 m) and
# 0.8 m long, with the same bed depth (the count scales with the floor area) and the
# parameters from the angle of repose. Compare with Org in doe_sandbin.yaml (seed 1).
name: katinas2025-width
case: sandbin.yaml
conditions:
  Org_w04: {tool.element: Org, bin.width_m: 0.4, bin.length_m: 0.8, particles.count: 34400}
targets:
  - {measure: draught_N, condition: Org_w04, mean: 42.4, sd: 2.009, n: 3}
  - {measure: energy_J, condition: Org_w04, mean: 8.89, sd: 0.421, n: 3}
design:
  kind: table
  table:
    - {}
optimiser: {kind: none, replicates: 1}
budget: 1
