# kure2021 Table 3 replayed: the authors' 18 manual runs as an explicit design, to compare
# the response trends (E 8 -> 1.7 MPa; rolling resistance off against 0.12-0.20).
# Rocky's dynamic friction has no LIGGGHTS counterpart: the static value is used.
name: kure2021-table3
case: case.yaml
parameters:
  E: {bounds: [1.5e6, 8.0e6], scale: log}
  rolling_resistance: {levels: ["off", 0.12, 0.14, 0.15, 0.17, 0.2]}
  mu_tool: {levels: [0.4, 0.5]}
conditions:
  wing0: {tool.wing: 0}
targets:
  - {measure: draught_N, condition: wing0, mean: 57.3, sd: 2.9, n: 3}
design:
  kind: table
  table:
    - {E: 8e+06, rolling_resistance: off, mu_tool: 0.5}   # run 1: paper 375.4 N
    - {E: 6e+06, rolling_resistance: off, mu_tool: 0.5}   # run 2: paper 344.6 N
    - {E: 4e+06, rolling_resistance: off, mu_tool: 0.5}   # run 3: paper 330.4 N
    - {E: 2e+06, rolling_resistance: off, mu_tool: 0.5}   # run 4: paper 256.1 N
    - {E: 2e+06, rolling_resistance: 0.15, mu_tool: 0.5}   # run 5: paper 66.5 N
    - {E: 2e+06, rolling_resistance: 0.17, mu_tool: 0.5}   # run 6: paper 70.6 N
    - {E: 2e+06, rolling_resistance: 0.2, mu_tool: 0.5}   # run 7: paper 78.6 N
    - {E: 1.9e+06, rolling_resistance: 0.15, mu_tool: 0.5}   # run 8: paper 66.5 N
    - {E: 1.9e+06, rolling_resistance: 0.17, mu_tool: 0.5}   # run 9: paper 70.9 N
    - {E: 1.9e+06, rolling_resistance: 0.17, mu_tool: 0.5}   # run 10: paper 64.4 N
    - {E: 1.9e+06, rolling_resistance: 0.17, mu_tool: 0.4}   # run 11: paper 63.8 N
    - {E: 2e+06, rolling_resistance: 0.15, mu_tool: 0.4}   # run 12: paper 61.4 N
    - {E: 2e+06, rolling_resistance: 0.14, mu_tool: 0.4}   # run 13: paper 59.5 N
    - {E: 1.9e+06, rolling_resistance: 0.14, mu_tool: 0.4}   # run 14: paper 58.2 N
    - {E: 1.8e+06, rolling_resistance: 0.14, mu_tool: 0.4}   # run 15: paper 58.6 N
    - {E: 1.8e+06, rolling_resistance: 0.12, mu_tool: 0.4}   # run 16: paper 55.1 N
    - {E: 1.7e+06, rolling_resistance: 0.14, mu_tool: 0.4}   # run 17: paper 56.2 N
    - {E: 1.7e+06, rolling_resistance: 0.12, mu_tool: 0.4}   # run 18: paper 54.7 N
optimiser: {kind: none}
budget: 18
jobs: 2
