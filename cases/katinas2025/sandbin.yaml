# katinas2025 sand bin at reduced scale: the 20 x 20 mm ripper holder with an element at
# its foot, 0.1 m deep at 0.1 m/s.
# The paper: 1.5 x 0.5 m bin, 0.8 million 5 mm spheres, draught and energy over 0.3-0.5 m.
# Here: 0.6 x 0.2 m, 8 mm spheres (the angle of repose's), the bed about 0.17 m deep,
# window 0.15-0.35 m of travel. Why (results/reduced/katinas2025/, docs/papers.md):
# - 12 mm spheres put Org's draught 41 % over the experiment; 8 mm ones, in this bin with
#   the same bed depth, gave 20 % less (doe_spheres.yaml, 2026-12-18).
# - With 12 mm spheres this 0.6 m bin and its window gave 60.7 N, the 1.0 m bin over
#   0.3-0.5 m 59.9 N: the trace is level from 0.15 m, and the shorter bin is what makes
#   8 mm affordable (43.5k spheres, about 1 h a pass on one core; 1.0 m would be 72k).
# - A bin twice as wide gave -3.6 %, within the noise (doe_width.yaml).
# - Those passes placed the tool from the whole bed's mean surface, 4-6 mm under the sand in
#   its path: they cut 4-6 % deeper than 0.1 m. Since 2026-12-24 the depth is taken from the
#   path (tool.depth_from: path; results/bench/depth_reference/).
test: sandbin
name: katinas2025-sandbin
particles: {radius_m: 0.004, count: 43500, density_kg_m3: 2650}
material: {youngs_modulus_Pa: 1.7e6, poisson_ratio: 0.3, tool_youngs_modulus_Pa: 2.2e9}
contact: {law: rocky}   # Rocky: hysteretic linear spring, type C rolling (docs/contact.md)
sand_sand: {friction: 0.7, restitution: 0.3, rolling_friction: 0.14}   # from the AoR step
sand_tool: {friction: 0.4, restitution: 0.3, rolling_friction: 0.14}   # Table 2 sand-geometry
sand_wall: {friction: 0.4, restitution: 0.3, rolling_friction: 0.14}
bin: {length_m: 0.6, width_m: 0.2, fill_height_m: 0.5, fill_s: 1.0, clearance_m: 0.08, box_height_m: 0.6}
# travel 0.36 m: the window ends at 0.35 m, and what the tool meets after it cannot reach back
# into the trace before it; 0.4 m cost 10 % more a pass for nothing (2026-12-22)
tool: {kind: ripper, element: Org, depth_m: 0.10, speed_m_s: 0.10, travel_m: 0.36, sample_every_s: 0.01}
measure: {window_m: [0.15, 0.35]}
