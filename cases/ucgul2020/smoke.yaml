# CI smoke of the ucgul2020 flow: a 0.2 m mouldboard in a tiny cohesive bed.
test: plough
name: ucgul2020-smoke
particles: {radius_m: 0.02, radius_spread: 0.25, count: 1500, density_kg_m3: 2600}
material: {youngs_modulus_Pa: 5.0e6, tool_youngs_modulus_Pa: 2.0e11, wall_youngs_modulus_Pa: 2.0e11}
contact: {yield_strength_Pa: 2.0e6, plasticity_depth: 0.01}
sand_sand: {friction: 0.6, restitution: 0.3, rolling_friction: 0.14, cohesion_J_m3: 10540}
sand_tool: {friction: 0.45, restitution: 0.3, rolling_friction: 0.14}
sand_wall: {friction: 0.45, restitution: 0.3, rolling_friction: 0.14}
bin: {length_m: 0.8, width_m: 0.5, fill_height_m: 0.6, fill_s: 0.8, clearance_m: 0.4, box_height_m: 0.8}
tool: {kind: mouldboard, width_m: 0.2, depth_m: 0.12, speed_m_s: 2.778, travel_m: 0.75, sample_every_s: 0.002}
measure: {window_m: [0.3, 0.7], furrow: true}
