# CI smoke of the katinas2025 sand-bin flow: coarse particles, fast short pass.
test: sandbin
name: katinas2025-sandbin-smoke
particles: {radius_m: 0.008, count: 2500, density_kg_m3: 2650}
material: {youngs_modulus_Pa: 1.7e6}   # the paper's Table 2
contact: {law: rocky}   # Rocky: hysteretic linear spring, type C rolling (docs/contact.md)
sand_sand: {friction: 0.7, restitution: 0.3, rolling_friction: 0.14}
sand_tool: {friction: 0.4, restitution: 0.3, rolling_friction: 0.14}
sand_wall: {friction: 0.4, restitution: 0.3, rolling_friction: 0.14}
bin: {length_m: 0.4, width_m: 0.16, fill_height_m: 0.45, fill_s: 0.7, clearance_m: 0.08, box_height_m: 0.55}
tool: {kind: ripper, element: Org, depth_m: 0.08, speed_m_s: 0.2, travel_m: 0.2}
measure: {window_m: [0.1, 0.19]}
