# CI smoke of the katinas2025 angle-of-repose flow: tiny pile, fast lift.
test: angle_of_repose
name: katinas2025-aor-smoke
particles: {radius_m: 0.004, count: 500, density_kg_m3: 2650}
material: {youngs_modulus_Pa: 1.7e6}   # the paper's Table 2
contact: {law: rocky}   # Rocky: hysteretic linear spring, type C rolling (docs/contact.md)
sand_sand: {friction: 0.7, restitution: 0.3, rolling_friction: 0.14}
sand_tool: {friction: 0.4, restitution: 0.3, rolling_friction: 0.14}
sand_wall: {friction: 0.4, restitution: 0.3, rolling_friction: 0.14}
cylinder: {lift_speed_m_s: 0.05, lift_height_m: 0.07, settle_s: 0.12, rest_s: 0.15, plate_radius_m: 0.2}
