# Smoke case: an inclined blade (a crude mouldboard) through a cohesive bed at 1.25 m/s.
test: plough
name: smoke-plough
particles:
  radius_m: 0.0125
  count: 3000
  density_kg_m3: 2600
material:
  youngs_modulus_Pa: 1.7e6
sand_sand: {friction: 0.6, restitution: 0.3, rolling_friction: 0.14, cohesion_J_m3: 10540}
sand_tool: {friction: 0.45, restitution: 0.3, rolling_friction: 0.14}
sand_wall: {friction: 0.45, restitution: 0.3, rolling_friction: 0.14}
bin:
  length_m: 0.7
  width_m: 0.3
  fill_height_m: 0.45
  fill_s: 1.0
  clearance_m: 0.3
  box_height_m: 0.6
tool:
  kind: blade
  width_m: 0.1
  height_m: 0.3     # blade length along its slope
  rake_deg: 45
  depth_m: 0.15
  speed_m_s: 1.25
  travel_m: 0.4
  sample_every_s: 0.002
measure:
  window_m: [0.15, 0.38]
  furrow: true
