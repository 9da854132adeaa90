# katinas2025 sand bin at reduced scale: the 20 x 20 mm ripper holder with an element at
# its foot, 0.1 m deep at 0.1 m/s; draught and energy over 0.3-0.5 m of travel.
# The paper: 1.5 x 0.5 m bin, 0.8 million 5 mm spheres. Here: 1.0 x 0.2 m, 12 mm spheres,
# so the 0.3-0.5 m window ends 0.5 m before the far wall (the 0.65 m bin left 0.15 m); the
# bed stays about 0.16 m deep. calib render estimates 18 min a pass on one core.
test: sandbin
name: katinas2025-sandbin
particles: {radius_m: 0.006, count: 21500, density_kg_m3: 2650}
material: {youngs_modulus_Pa: 1.7e6, poisson_ratio: 0.3, tool_youngs_modulus_Pa: 2.2e9}
contact: {law: rocky}   # Rocky: hysteretic linear spring, type C rolling (docs/contact.md)
sand_sand: {friction: 0.7, restitution: 0.3, rolling_friction: 0.14}   # from the AoR step
sand_tool: {friction: 0.4, restitution: 0.3, rolling_friction: 0.14}   # Table 2 sand-geometry
sand_wall: {friction: 0.4, restitution: 0.3, rolling_friction: 0.14}
bin: {length_m: 1.0, width_m: 0.2, fill_height_m: 0.5, fill_s: 1.0, clearance_m: 0.08, box_height_m: 0.6}
tool: {kind: ripper, element: Org, depth_m: 0.10, speed_m_s: 0.10, travel_m: 0.55, sample_every_s: 0.01}
measure: {window_m: [0.3, 0.5]}
