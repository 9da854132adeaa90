# katinas2025 angle of repose at paper scale: the paper's 5 mm spheres, lifted at its
# 0.00325 m/s. 6000 spheres are poured into the 100 mm cylinder (about 0.08 m settled, so the lift is 0.09 m); at
# 2.8 M sphere-steps per second of one core that is about 63 min a run (1.9 M steps).
test: angle_of_repose
name: katinas2025-aor-paper
particles: {radius_m: 0.0025, count: 6000, density_kg_m3: 2650}
material: {youngs_modulus_Pa: 1.7e6, poisson_ratio: 0.3, tool_youngs_modulus_Pa: 2.2e9}
contact: {law: rocky}   # Rocky: hysteretic linear spring, type C rolling (docs/contact.md)
sand_sand: {friction: 0.7, restitution: 0.3, rolling_friction: 0.14}
sand_tool: {friction: 0.4, restitution: 0.3, rolling_friction: 0.14}
sand_wall: {friction: 0.4, restitution: 0.3, rolling_friction: 0.14}
cylinder: {inner_diameter_m: 0.1, height_m: 0.2, fill_height_m: 0.19, lift_speed_m_s: 0.00325,
           lift_height_m: 0.09, settle_s: 0.25, rest_s: 0.3, plate_radius_m: 0.2}
