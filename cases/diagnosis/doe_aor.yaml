# The baseline model of a pile diagnosis: the smoke angle-of-repose case at its fast lift.
# Recordings are a per-pour table (run, seed, angle_deg[, pile_height_m, base_radius_m]).
name: diagnosis-aor-baseline
case: ../smoke/aor.yaml
conditions:
  fast_lift: {}
design: {kind: none}
optimiser: {kind: none}
budget: 1
