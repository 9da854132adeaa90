# kure2021 for calib diagnose: the four wings as conditions (Table 4's measured means are
# in recordings_table4.csv). Run with --params-from the calibration's best.yaml.
name: kure2021-diagnose
case: case.yaml
conditions:
  wing0: {tool.wing: 0}
  wing1: {tool.wing: 1}
  wing2: {tool.wing: 2}
  wing3: {tool.wing: 3}
design: {kind: none}
optimiser: {kind: none}
budget: 1
