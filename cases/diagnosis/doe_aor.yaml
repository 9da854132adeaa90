# The baseline model of a pile diagnosis: the smoke angle-of-repose case at its fast lift.
# Recordings are a per-pour table (run, seed, angle_deg[, pile_height_m, base_radius_m,
# fill_bulk_density_kg_m3]). The fill is weighed, as a lab weighs the filled cylinder: the
# angle alone moves with rolling resistance and sliding friction alike, the fill's bulk
# density tells them apart.
name: diagnosis-aor-baseline
case: ../smoke/aor.yaml
conditions:
  # settled longer than the smoke case, so the fill is at rest when it is weighed
  fast_lift: {cylinder.weigh_fill: true, cylinder.settle_s: 0.35}
design: {kind: none}
optimiser: {kind: none}
budget: 1
