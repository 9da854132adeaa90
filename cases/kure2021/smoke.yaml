# kure2021 flow at tiny scale for CI: same tine and wing, few coarse particles, short pass.
test: sandbin
name: kure2021-smoke
particles: {radius_m: 0.01, count: 2500, density_kg_m3: 2650}
material: {youngs_modulus_Pa: 2.0e6, tool_youngs_modulus_Pa: 2.2e9}
contact: {law: rocky}   # Rocky: hysteretic linear spring, type C rolling (docs/contact.md)
sand_sand: {friction: 0.7, restitution: 0.3, rolling_friction: 0.14}
sand_tool: {friction: 0.4, restitution: 0.3, rolling_friction: 0.14}
sand_wall: {friction: 0.5, restitution: 0.3, rolling_friction: 0.14}
bin: {length_m: 0.45, width_m: 0.3, fill_height_m: 0.45, fill_s: 0.7, clearance_m: 0.15, box_height_m: 0.55}
tool: {kind: tine, wing: 0, depth_m: 0.08, speed_m_s: 0.2, travel_m: 0.16}
measure: {window_m: [0.08, 0.15]}
