# katinas2025: does the sphere size put the sand bin's draught 41 % over the experiment?
# The original element in one short bin (0.6 x 0.2 m, the 0.2 m width shown not to matter
# by doe_width.yaml), with 12 mm spheres (the 14-element run's) and with 8 mm ones (the
# angle of repose's), the same bed depth (the count scales with the sphere volume) and the
# parameters from the angle of repose. Window 0.15-0.35 m: the 1.0 m bin's trace is level
# from about 0.15 m. calib render: about 8 and 41 min a pass on one core (measured passes
# have taken about twice calib render's estimate), plus 2 and 10 min of bed.
# calib run cases/katinas2025/doe_spheres.yaml --jobs 2 --params-from <aor>/best.yaml
name: katinas2025-spheres
case: sandbin.yaml
conditions:
  Org_d12: {tool.element: Org, bin.length_m: 0.6, tool.travel_m: 0.4, measure.window_m: [0.15, 0.35],
            particles.radius_m: 0.006, particles.count: 12900}
  Org_d8: {tool.element: Org, bin.length_m: 0.6, tool.travel_m: 0.4, measure.window_m: [0.15, 0.35],
           particles.radius_m: 0.004, particles.count: 43500}
targets:
  - {measure: draught_N, condition: Org_d12, mean: 42.4, sd: 2.009, n: 3}
  - {measure: draught_N, condition: Org_d8, mean: 42.4, sd: 2.009, n: 3}
design:
  kind: table
  table:
    - {}
optimiser: {kind: none, replicates: 1}
budget: 2
