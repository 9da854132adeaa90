# katinas2025 step 2: the original element and the 13 bulbous-bow elements in the sand bin,
# with the parameters calibrated on the angle of repose (run with --params-from its best.yaml).
# Targets: Table 3's experiment (draught over 0.3-0.5 m of travel, sd = standard error x sqrt(3);
# energy scatter assumed equal to the draught's relative scatter). Nothing is fitted here:
# every element is a prediction.
name: katinas2025-sandbin
case: sandbin.yaml
conditions:
  Org: {tool.element: Org}
  D1: {tool.element: D1}
  D2: {tool.element: D2}
  D3: {tool.element: D3}
  O1: {tool.element: O1}
  O2: {tool.element: O2}
  O3: {tool.element: O3}
  O4: {tool.element: O4}
  N1: {tool.element: N1}
  N2: {tool.element: N2}
  N3: {tool.element: N3}
  N4: {tool.element: N4}
  N5: {tool.element: N5}
  N6: {tool.element: N6}
targets:
  - {measure: draught_N, condition: Org, mean: 42.4, sd: 2.009, n: 3}
  - {measure: draught_N, condition: D1, mean: 42.0, sd: 2.546, n: 3}
  - {measure: draught_N, condition: D2, mean: 42.2, sd: 2.113, n: 3}
  - {measure: draught_N, condition: D3, mean: 44.1, sd: 1.351, n: 3}
  - {measure: draught_N, condition: O1, mean: 41.0, sd: 2.165, n: 3}
  - {measure: draught_N, condition: O2, mean: 41.8, sd: 3.862, n: 3}
  - {measure: draught_N, condition: O3, mean: 42.0, sd: 1.888, n: 3}
  - {measure: draught_N, condition: O4, mean: 41.2, sd: 1.645, n: 3}
  - {measure: draught_N, condition: N1, mean: 40.3, sd: 2.148, n: 3}
  - {measure: draught_N, condition: N2, mean: 39.6, sd: 1.645, n: 3}
  - {measure: draught_N, condition: N3, mean: 44.2, sd: 1.853, n: 3}
  - {measure: draught_N, condition: N4, mean: 42.1, sd: 2.390, n: 3}
  - {measure: draught_N, condition: N5, mean: 40.1, sd: 2.148, n: 3}
  - {measure: draught_N, condition: N6, mean: 42.7, sd: 2.737, n: 3}
  - {measure: energy_J, condition: Org, mean: 8.89, sd: 0.421, n: 3}
  - {measure: energy_J, condition: D1, mean: 8.78, sd: 0.532, n: 3}
  - {measure: energy_J, condition: D2, mean: 8.57, sd: 0.429, n: 3}
  - {measure: energy_J, condition: D3, mean: 9.26, sd: 0.284, n: 3}
  - {measure: energy_J, condition: O1, mean: 8.57, sd: 0.453, n: 3}
  - {measure: energy_J, condition: O2, mean: 8.77, sd: 0.810, n: 3}
  - {measure: energy_J, condition: O3, mean: 8.75, sd: 0.393, n: 3}
  - {measure: energy_J, condition: O4, mean: 9.71, sd: 0.388, n: 3}
  - {measure: energy_J, condition: N1, mean: 8.45, sd: 0.450, n: 3}
  - {measure: energy_J, condition: N2, mean: 8.27, sd: 0.344, n: 3}
  - {measure: energy_J, condition: N3, mean: 9.26, sd: 0.388, n: 3}
  - {measure: energy_J, condition: N4, mean: 8.81, sd: 0.500, n: 3}
  - {measure: energy_J, condition: N5, mean: 8.41, sd: 0.450, n: 3}
  - {measure: energy_J, condition: N6, mean: 8.95, sd: 0.574, n: 3}
design:
  kind: table
  table:
    - {}
optimiser: {kind: none, replicates: 2}
budget: 28
jobs: 2
