# A small sand bin for diagnosis scenarios: a 30 mm box tine at three depths.
test: sandbin
name: diagnosis-bin
particles: {radius_m: 0.008, count: 2600, density_kg_m3: 2650}
material: {youngs_modulus_Pa: 1.7e6}
sand_sand: {friction: 0.7, restitution: 0.3, rolling_friction: 0.14}
sand_tool: {friction: 0.4, restitution: 0.3, rolling_friction: 0.14}
sand_wall: {friction: 0.5, restitution: 0.3, rolling_friction: 0.14}
bin: {length_m: 0.36, width_m: 0.16, fill_height_m: 0.42, fill_s: 0.7, clearance_m: 0.05, box_height_m: 0.5}
tool: {kind: box, width_m: 0.03, thickness_m: 0.01, height_m: 0.25, depth_m: 0.08, speed_m_s: 0.25,
       travel_m: 0.2, sample_every_s: 0.01}
measure: {window_m: [0.08, 0.19]}
