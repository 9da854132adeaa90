# Smoke case: a 30 mm box tine through a small sand bin, 0.08 m deep at 0.1 m/s.
test: sandbin
name: smoke-sandbin
particles:
  radius_m: 0.008
  count: 3000
  density_kg_m3: 2650
material:
  youngs_modulus_Pa: 1.7e6
sand_sand: {friction: 0.7, restitution: 0.3, rolling_friction: 0.14}
sand_tool: {friction: 0.4, restitution: 0.3, rolling_friction: 0.14}
sand_wall: {friction: 0.5, restitution: 0.3, rolling_friction: 0.14}
bin:
  length_m: 0.4
  width_m: 0.2
  fill_height_m: 0.35
  fill_s: 0.8
  clearance_m: 0.05
  box_height_m: 0.45
tool:
  kind: box
  width_m: 0.03
  thickness_m: 0.01
  height_m: 0.25
  depth_m: 0.08
  speed_m_s: 0.1
  travel_m: 0.2
measure:
  window_m: [0.08, 0.19]
