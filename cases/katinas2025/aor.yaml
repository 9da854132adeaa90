# katinas2025 angle of repose (lifting cylinder, ID 100 mm) at reduced scale: 8 mm spheres
# (the paper: 5 mm), lifted at the paper's 0.00325 m/s. The lift speed matters (a faster
# lift leaves a lower pile), so the reduced case keeps the paper's speed and coarsens only
# the spheres: about 6 min a run on one core (0.92 M steps of 1200 spheres).
test: angle_of_repose
name: katinas2025-aor
particles: {radius_m: 0.004, count: 1200, density_kg_m3: 2650}
material: {youngs_modulus_Pa: 1.7e6, poisson_ratio: 0.3, tool_youngs_modulus_Pa: 2.2e9}
contact: {law: rocky}   # Rocky: hysteretic linear spring, type C rolling (docs/contact.md)
sand_sand: {friction: 0.7, restitution: 0.3, rolling_friction: 0.14}
sand_tool: {friction: 0.4, restitution: 0.3, rolling_friction: 0.14}   # sand-geometry (cylinder)
sand_wall: {friction: 0.4, restitution: 0.3, rolling_friction: 0.14}   # sand-geometry (plate)
cylinder:
  inner_diameter_m: 0.100
  height_m: 0.20
  fill_height_m: 0.19
  lift_speed_m_s: 0.00325
  lift_height_m: 0.07
  settle_s: 0.25
  rest_s: 0.3
  plate_radius_m: 0.2
