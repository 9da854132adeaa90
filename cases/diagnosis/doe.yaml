# The baseline model a diagnosis starts from: the small bin at three tool depths.
name: diagnosis-baseline
case: case.yaml
conditions:
  d05: {tool.depth_m: 0.05}
  d07: {tool.depth_m: 0.07}
  d09: {tool.depth_m: 0.09}
design: {kind: none}
optimiser: {kind: none}
budget: 1
