# Smoke case: lifting-cylinder angle of repose at reduced particle count (`calib render`
# estimates 0.7 min on one core). Fast lift (0.05 m/s) gives a lower angle than the paper's 0.00325 m/s.
test: angle_of_repose
name: smoke-aor
particles:
  radius_m: 0.004          # 8 mm spheres: coarse, for speed
  count: 1200
  density_kg_m3: 2650
  seed: 1
material:
  youngs_modulus_Pa: 1.7e6
  poisson_ratio: 0.3
sand_sand: {friction: 0.7, restitution: 0.3, rolling_friction: 0.14}
sand_tool: {friction: 0.4, restitution: 0.3, rolling_friction: 0.14}   # the cylinder
sand_wall: {friction: 0.7, restitution: 0.3, rolling_friction: 0.14}   # the plate
cylinder:
  inner_diameter_m: 0.100
  height_m: 0.20          # tall enough to pour the sample loosely
  fill_height_m: 0.19
  lift_speed_m_s: 0.05
  lift_height_m: 0.10
  settle_s: 0.25
  rest_s: 0.3
  plate_radius_m: 0.2
