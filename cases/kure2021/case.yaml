# kure2021 at reduced scale: soil box with the tine and its wing (type 0 = 45 deg), 0.1 m
# deep at 0.1 m/s. The paper: 1.5 x 0.5 x 0.5 m box, 97,072 spheres of 10 mm (Rocky DEM).
# Here: 0.6 x 0.5 m bin with a bed about 0.27 m deep (about 23k spheres of 16 mm): the side
# walls are 0.25 m from the tine's centre and about 0.17 m of bed stays under the tool
# (the earlier 0.3 m wide bin had its walls 0.10 m from the wing and 70 mm under it).
# Its finished flow (results/reduced/kure2021/) placed the tool from the whole bed's mean
# surface, 9.6 mm under the soil in the wing's path: 10 % deeper than 0.1 m. Runs since
# 2026-12-24 take the depth from the path (tool.depth_from: path), so they have new keys.
test: sandbin
name: kure2021-reduced
particles:
  radius_m: 0.008
  count: 22700
  density_kg_m3: 2650        # particle density; the paper's bulk density is 1533 kg/m3
material:
  youngs_modulus_Pa: 2.0e6   # searched (Table 3: 8 down to 1.7 MPa)
  poisson_ratio: 0.3
  tool_youngs_modulus_Pa: 2.2e9   # PET-G, printed tool
contact: {law: rocky}   # Rocky: hysteretic linear spring, type C rolling (docs/contact.md)
sand_sand: {friction: 0.7, restitution: 0.3, rolling_friction: 0.14}   # Table 2 (static)
sand_tool: {friction: 0.4, restitution: 0.3, rolling_friction: 0.14}   # Table 2: DoE
sand_wall: {friction: 0.5, restitution: 0.3, rolling_friction: 0.14}
bin:
  length_m: 0.6
  width_m: 0.5
  fill_height_m: 0.62          # pour region: insert/pack places spheres at a solid fraction of ~0.3
  fill_s: 1.2
  resettle_s: 0.1              # each E settles the bed to its own overlaps before the pass
  clearance_m: 0.15
  box_height_m: 0.7
tool:
  kind: tine
  wing: 0
  depth_m: 0.10
  speed_m_s: 0.10
  travel_m: 0.45
measure:
  window_m: [0.2, 0.4]       # the paper's active length: 0.2 m of fully engaged travel
