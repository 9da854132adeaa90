# katinas2025 for calib diagnose: the 14 elements as conditions (Table 3's measured
# draught in recordings_table3.csv). Run with --params-from the AoR calibration's best.yaml.
name: katinas2025-diagnose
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
design: {kind: none}
optimiser: {kind: none}
budget: 1
