# The bad-input corpus: tests/test_bad_inputs.py runs each entry through the CLI.
# case_set/doe_set: dotted keys to set in a shipped case/doe (__delete__ removes one).
- id: name-newline
  command: simulate
  case: smoke/aor
  case_set:
    name: 'a

      shell touch PWNED'
  exit: 2
  message: letters, digits
- id: name-carriage-return
  command: simulate
  case: smoke/aor
  case_set:
    name: "a\rshell touch PWNED"
  exit: 2
  message: letters, digits
- id: name-space
  command: simulate
  case: smoke/aor
  case_set:
    name: my case
  exit: 2
  message: letters, digits
- id: name-ampersand
  command: simulate
  case: smoke/aor
  case_set:
    name: x&
  exit: 2
  message: letters, digits
- id: name-dollar
  command: simulate
  case: smoke/aor
  case_set:
    name: ${x}
  exit: 2
  message: letters, digits
- id: element-newline
  command: simulate
  case: smoke/sandbin
  case_set:
    tool.kind: ripper
    tool.element: 'Org

      shell x'
  exit: 2
  message: letters, digits
- id: unknown-section
  command: simulate
  case: smoke/aor
  case_set:
    particle:
      radius_m: 0.004
  exit: 2
  message:
  - unknown key
  - particles
- id: misspelled-key
  command: simulate
  case: smoke/aor
  case_set:
    particles.raduis_m: 0.004
  exit: 2
  message: did you mean 'radius_m'
- id: missing-radius
  command: simulate
  case: smoke/aor
  case_set:
    particles.radius_m: __delete__
  exit: 2
  message:
  - required key is missing
  - particles.radius_m
- id: missing-count
  command: simulate
  case: smoke/aor
  case_set:
    particles.count: __delete__
  exit: 2
  message:
  - required key is missing
  - particles.count
- id: missing-test
  command: simulate
  case: smoke/aor
  case_set:
    test: __delete__
  exit: 2
  message:
  - required key is missing
  - test
- id: unknown-test
  command: simulate
  case: smoke/aor
  case_set:
    test: pile
  exit: 2
  message:
  - not one of
  - test
- id: radius-negative
  command: simulate
  case: smoke/aor
  case_set:
    particles.radius_m: -0.004
  exit: 2
  message:
  - must be > 0
  - radius_m
- id: radius-text
  command: simulate
  case: smoke/aor
  case_set:
    particles.radius_m: big
  exit: 2
  message:
  - expected a finite number
  - radius_m
- id: count-float
  command: simulate
  case: smoke/aor
  case_set:
    particles.count: 1500.5
  exit: 2
  message:
  - expected an integer
  - count
- id: count-zero
  command: simulate
  case: smoke/aor
  case_set:
    particles.count: 0
  exit: 2
  message:
  - must be in
  - count
- id: count-huge
  command: simulate
  case: smoke/aor
  case_set:
    particles.count: 1000000000
  exit: 2
  message:
  - must be in
  - count
- id: seed-zero
  command: simulate
  case: smoke/aor
  case_set:
    particles.seed: 0
  exit: 2
  message:
  - must be in
  - seed
- id: seed-too-large
  command: simulate
  case: smoke/aor
  case_set:
    particles.seed: 60000
  exit: 2
  message:
  - must be in
  - seed
- id: density-negative
  command: simulate
  case: smoke/aor
  case_set:
    particles.density_kg_m3: -2650
  exit: 2
  message:
  - must be in [100, 20000] kg/m3
  - density
- id: density-in-g-cm3
  command: simulate
  case: smoke/aor
  case_set:
    particles.density_kg_m3: 2.65
  exit: 2
  message:
  - is it in g/cm3?
  - density_kg_m3
- id: E-negative
  command: simulate
  case: smoke/aor
  case_set:
    material.youngs_modulus_Pa: -1700000.0
  exit: 2
  message:
  - must be in [1000, 1e+13] Pa
  - youngs_modulus_Pa
- id: E-denormal
  command: simulate
  case: smoke/aor
  case_set:
    material.youngs_modulus_Pa: 5.0e-324
  exit: 2
  message:
  - must be in [1000, 1e+13] Pa
  - youngs_modulus_Pa
- id: settle-absurd
  command: simulate
  case: smoke/aor
  case_set:
    cylinder.settle_s: 1.0e+308
  exit: 2
  message:
  - at most 10000 s of simulated time
  - settle_s
- id: E-infinite
  command: simulate
  case: smoke/aor
  case_set:
    material.youngs_modulus_Pa: .inf
  exit: 2
  message:
  - finite
  - youngs_modulus_Pa
- id: E-nan
  command: simulate
  case: smoke/aor
  case_set:
    material.youngs_modulus_Pa: .nan
  exit: 2
  message:
  - finite
  - youngs_modulus_Pa
- id: poisson-minus-3
  command: simulate
  case: smoke/aor
  case_set:
    material.poisson_ratio: -3.0
  exit: 2
  message:
  - must be in
  - poisson_ratio
- id: poisson-0.7
  command: simulate
  case: smoke/aor
  case_set:
    material.poisson_ratio: 0.7
  exit: 2
  message:
  - must be in
  - poisson_ratio
- id: tool-poisson-0.5
  command: simulate
  case: smoke/aor
  case_set:
    material.tool_poisson_ratio: 0.5
  exit: 2
  message:
  - must be in
  - tool_poisson_ratio
- id: spread-1.5
  command: simulate
  case: smoke/aor
  case_set:
    particles.radius_spread: 1.5
  exit: 2
  message:
  - must be in
  - radius_spread
- id: spread-negative
  command: simulate
  case: smoke/aor
  case_set:
    particles.radius_spread: -0.1
  exit: 2
  message:
  - must be in
  - radius_spread
- id: friction-negative
  command: simulate
  case: smoke/aor
  case_set:
    sand_sand.friction: -0.5
  exit: 2
  message:
  - must be >= 0
  - sand_sand.friction
- id: friction-infinite
  command: simulate
  case: smoke/aor
  case_set:
    sand_sand.friction: .inf
  exit: 2
  message:
  - finite
  - sand_sand.friction
- id: restitution-zero
  command: simulate
  case: smoke/aor
  case_set:
    sand_sand.restitution: 0.0
  exit: 2
  message:
  - must be in [0.01, 1]
  - restitution
- id: restitution-1.5
  command: simulate
  case: smoke/aor
  case_set:
    sand_tool.restitution: 1.5
  exit: 2
  message:
  - must be in [0.01, 1]
  - sand_tool.restitution
- id: rolling-text
  command: simulate
  case: smoke/aor
  case_set:
    sand_sand.rolling_friction: lots
  exit: 2
  message:
  - a number or 'off'
  - rolling_friction
- id: rolling-negative
  command: simulate
  case: smoke/aor
  case_set:
    sand_wall.rolling_friction: -0.1
  exit: 2
  message:
  - must be >= 0
  - sand_wall.rolling_friction
- id: cohesion-negative
  command: simulate
  case: smoke/aor
  case_set:
    sand_sand.cohesion_J_m3: -5.0
  exit: 2
  message:
  - must be in [0, 1e+08]
  - cohesion_J_m3
- id: stiffness-ratio-negative
  command: simulate
  case: smoke/aor
  case_set:
    contact.law: liggghts
    contact.stiffness_ratio: -2.0
  exit: 2
  message:
  - must be in [1, 10000]
  - stiffness_ratio
- id: stiffness-ratio-half
  command: simulate
  case: smoke/aor
  case_set:
    contact.law: liggghts
    contact.stiffness_ratio: 0.5
  exit: 2
  message:
  - must be in [1, 10000]
  - stiffness_ratio
- id: law-unknown
  command: simulate
  case: smoke/aor
  case_set:
    contact.law: hertz
  exit: 2
  message:
  - not one of
  - contact.law
- id: law-edem-no-yield
  command: simulate
  case: smoke/aor
  case_set:
    contact.law: edem
  exit: 2
  message: yield_strength_Pa
- id: yield-negative
  command: simulate
  case: smoke/aor
  case_set:
    contact.law: edem
    contact.yield_strength_Pa: -2000000.0
  exit: 2
  message:
  - must be in [1000, 1e+11] Pa
  - yield_strength_Pa
- id: cohesion-model-unknown
  command: simulate
  case: smoke/aor
  case_set:
    contact.cohesion_model: jkr
  exit: 2
  message:
  - not one of
  - cohesion_model
- id: timestep-negative
  command: simulate
  case: smoke/aor
  case_set:
    run.timestep_s: -1.0e-05
  exit: 2
  message:
  - must be > 0
  - timestep_s
- id: timestep-text
  command: simulate
  case: smoke/aor
  case_set:
    run.timestep_s: fast
  exit: 2
  message:
  - a number or 'auto'
  - timestep_s
- id: timestep-too-large-for-contact
  command: simulate
  case: smoke/aor
  case_set:
    run.timestep_s: 1.0e-04
  exit: 2
  message:
  - run.timestep_s is 0.0001 s
  - sqrt(m*/k_unload)
  - Set run.timestep_s to auto
- id: timestep-too-large-in-doe-range
  command: run
  case: smoke/aor
  case_set:
    run.timestep_s: 2.5e-05
  doe_set:
    parameters.E: {bounds: [1.0e+06, 1.0e+08], scale: log}
  exit: 2
  message:
  - at E = 
  - run.timestep_s is 2.5e-05 s
- id: np-zero
  command: simulate
  case: smoke/aor
  case_set:
    run.np: 0
  exit: 2
  message:
  - must be > 0
  - run.np
- id: timeout-negative
  command: simulate
  case: smoke/aor
  case_set:
    run.timeout_s: -5.0
  exit: 2
  message:
  - must be > 0
  - timeout_s
- id: thermo-zero
  command: simulate
  case: smoke/aor
  case_set:
    run.thermo_every: 0
  exit: 2
  message:
  - must be in [1, 2.14748e+09]
  - thermo_every
- id: particle-larger-than-cylinder
  command: simulate
  case: smoke/aor
  case_set:
    cylinder.inner_diameter_m: 0.01
  exit: 2
  message:
  - too large for a cylinder
  - radius_m
- id: cylinder-fill-below-a-diameter
  command: simulate
  case: smoke/aor
  case_set:
    cylinder.fill_height_m: 0.005
  exit: 2
  message:
  - no room to pour
  - fill_height_m
- id: cylinder-too-many-particles
  command: simulate
  case: smoke/aor
  case_set:
    particles.count: 100000
  exit: 2
  message:
  - pour region
  - particles.count
- id: lift-speed-zero
  command: simulate
  case: smoke/aor
  case_set:
    cylinder.lift_speed_m_s: 0.0
  exit: 2
  message:
  - must be > 0
  - lift_speed_m_s
- id: plate-radius-negative
  command: simulate
  case: smoke/aor
  case_set:
    cylinder.plate_radius_m: -0.2
  exit: 2
  message:
  - must be > 0
  - plate_radius_m
- id: tool-through-the-floor
  command: simulate
  case: smoke/sandbin
  case_set:
    tool.depth_m: 1.0
  exit: 2
  message:
  - reaches the floor
  - tool.depth_m
- id: tool-wider-than-bin
  command: simulate
  case: smoke/sandbin
  case_set:
    tool.width_m: 0.5
  exit: 2
  message:
  - does not fit
  - tool.width_m
- id: bed-density-negative
  command: simulate
  case: smoke/sandbin
  case_set:
    bin.bed_density_kg_m3: -1500.0
  exit: 2
  message:
  - must be in [100, 20000] kg/m3
  - bed_density_kg_m3
- id: bin-fill-below-a-diameter
  command: simulate
  case: smoke/sandbin
  case_set:
    bin.fill_height_m: 0.01
  exit: 2
  message:
  - no room to pour
  - bin.fill_height_m
- id: bin-too-many-particles
  command: simulate
  case: smoke/sandbin
  case_set:
    particles.count: 200000
  exit: 2
  message:
  - pour region
  - particles.count
- id: tool-kind-unknown
  command: simulate
  case: smoke/sandbin
  case_set:
    tool.kind: plow
  exit: 2
  message:
  - not one of
  - tool.kind
- id: tool-travel-past-the-box
  command: simulate
  case: smoke/sandbin
  case_set:
    tool.travel_m: 2.0
  exit: 2
  message:
  - end of its travel
  - travel_m
- id: tool-taller-than-the-box
  command: simulate
  case: smoke/sandbin
  case_set:
    bin.box_height_m: 0.3
    bin.fill_height_m: 0.3
  exit: 2
  message: ["case.yaml:", "key 'bin.box_height_m'", "raise bin.box_height_m above 0.304 m"]
- id: tool-behind-the-box
  command: simulate
  case: smoke/sandbin
  case_set:
    bin.clearance_m: 0.01
  exit: 2
  message: ["key 'bin.clearance_m'", "raise bin.clearance_m (room behind x = 0) above"]
- id: stl-without-file
  command: simulate
  case: smoke/sandbin
  case_set:
    tool.kind: stl
  exit: 2
  message: tool.file
- id: stl-file-missing
  command: simulate
  case: smoke/sandbin
  case_set:
    tool.kind: stl
    tool.file: nope.stl
  exit: 2
  message:
  - nope.stl
  - tool.file
- id: stl-file-truncated
  # meshio exits the interpreter on some broken ASCII STLs (SystemExit, not an exception)
  command: simulate
  case: smoke/sandbin
  case_set:
    tool.kind: stl
    tool.file: broken.stl
  files:
    broken.stl: "solid x\n facet normal 0 0 1\n outer loop\n vertex 0 0 0\n vertex 1 0 0\n endloop\n endfacet\nendsolid\n"
  exit: 2
  message:
  - broken.stl
  - cannot read as STL
- id: window-reversed
  command: simulate
  case: smoke/sandbin
  case_set:
    measure.window_m:
    - 0.3
    - 0.1
  exit: 2
  message:
  - x0 < x1
  - window_m
- id: window-one-number
  command: simulate
  case: smoke/sandbin
  case_set:
    measure.window_m:
    - 0.1
  exit: 2
  message:
  - x0 < x1
  - window_m
- id: furrow-maybe
  command: simulate
  case: smoke/plough
  case_set:
    measure.furrow: maybe
  exit: 2
  message:
  - true or false
  - furrow
- id: ripper-element-unknown
  command: simulate
  case: smoke/sandbin
  case_set:
    tool.kind: ripper
    tool.element: Zz
  exit: 2
  message:
  - unknown ripper element
  - tool.element
- id: wing-seven
  command: simulate
  case: smoke/sandbin
  case_set:
    tool.kind: tine
    tool.wing: 7
  exit: 2
  message:
  - not one of
  - tool.wing
- id: rake-negative
  command: simulate
  case: smoke/plough
  case_set:
    tool.kind: blade
    tool.rake_deg: -45.0
  exit: 2
  message:
  - must be in [0, 90)
  - rake_deg
- id: speed-zero
  command: simulate
  case: smoke/sandbin
  case_set:
    tool.speed_m_s: 0.0
  exit: 2
  message:
  - must be > 0
  - speed_m_s
- id: render-bad-case
  command: render
  case: smoke/aor
  case_set:
    particles.radius_m: -1.0
  exit: 2
  message: must be > 0
- id: contact-bad-case
  command: contact
  case: smoke/aor
  case_set:
    sand_sand.restitution: 2.0
  exit: 2
  message: must be in [0.01, 1]
- id: yaml-syntax
  command: simulate
  case_text: 'test: [angle_of_repose

    '
  exit: 2
  message: not valid YAML
- id: yaml-duplicate-key
  command: simulate
  case_text: 'test: sandbin

    test: plough

    '
  exit: 2
  message: duplicate key
- id: yaml-list
  command: simulate
  case_text: '- a

    - b

    '
  exit: 2
  message: expected a mapping
- id: yaml-empty
  command: simulate
  case_text: ''
  exit: 2
  message: expected a mapping
- id: yaml-tab-indent
  command: simulate
  case_text: "test: sandbin\nparticles:\n\tradius_m: 0.008\n"
  exit: 2
  message: not valid YAML
- id: case-file-missing
  command: simulate
  case_text: 'x: 1

    '
  args: []
  exit: 2
  message: file not found
  replace_case: '{tmp}/missing.yaml'
- id: set-without-equals
  command: simulate
  case: smoke/aor
  case_set: {}
  exit: 2
  message: NAME=VALUE
  args:
  - --set
  - mu_r
- id: set-unknown-parameter
  command: simulate
  case: smoke/aor
  case_set: {}
  exit: 2
  message: unknown parameter
  args:
  - --set
  - mu_x=0.2
- id: set-no-name
  command: simulate
  case: smoke/aor
  case_set: {}
  exit: 2
  message: no NAME before '='
  args:
  - --set
  - =1
- id: set-a-whole-section
  command: simulate
  case: smoke/aor
  case_set: {}
  exit: 2
  message:
  - sand_sand is a section
  - sand_sand.friction
  args:
  - --set
  - sand_sand=3
- id: render-timeout-too-short
  # render is the check before anything runs: it refuses what simulate would
  command: render
  case: smoke/sandbin
  case_set:
    run.timeout_s: 10
  exit: 2
  message:
  - run.timeout_s
  - " s"
- id: set-bad-value
  command: simulate
  case: smoke/aor
  case_set: {}
  exit: 2
  message: must be >= 0
  args:
  - --set
  - mu_r=-1
- id: set-name-injection
  command: simulate
  case: smoke/aor
  case_set: {}
  exit: 2
  message: letters, digits
  args:
  - --set
  - name=a&b
- id: np-negative
  command: simulate
  case: smoke/aor
  case_set: {}
  exit: 2
  message: --np -2
  args:
  - --np
  - '-2'
- id: out-is-a-file
  command: simulate
  case: smoke/aor
  case_set: {}
  exit: 2
  message: not a directory
  args:
  - --out
  - '{tmp}/afile/x'
  touch:
  - afile
- id: budget-zero
  command: run
  case: smoke/aor
  doe: smoke/doe_aor
  doe_set:
    budget: 0
  exit: 2
  message:
  - must be > 0
  - budget
- id: budget-negative
  command: run
  case: smoke/aor
  doe: smoke/doe_aor
  doe_set:
    budget: -5
  exit: 2
  message:
  - must be > 0
  - budget
- id: budget-option-zero
  command: run
  case: smoke/aor
  doe: smoke/doe_aor
  doe_set: {}
  exit: 2
  message: at least 1
  args:
  - --budget
  - '0'
- id: jobs-option-negative
  command: run
  case: smoke/aor
  doe: smoke/doe_aor
  doe_set: {}
  exit: 2
  message: --jobs -2
  args:
  - --jobs
  - '-2'
- id: jobs-zero
  command: run
  case: smoke/aor
  doe: smoke/doe_aor
  doe_set:
    jobs: 0
  exit: 2
  message:
  - must be > 0
  - jobs
- id: batch-negative
  command: run
  case: smoke/aor
  doe: smoke/doe_aor
  doe_set:
    optimiser.batch: -1
  exit: 2
  message:
  - must be >= 0
  - batch
- id: design-runs-negative
  command: run
  case: smoke/aor
  doe: smoke/doe_aor
  doe_set:
    design.runs: -4
  exit: 2
  message:
  - must be >= 0
  - design.runs
- id: design-kind-unknown
  command: run
  case: smoke/aor
  doe: smoke/doe_aor
  doe_set:
    design.kind: random
  exit: 2
  message:
  - not one of
  - design.kind
- id: optimiser-kind-unknown
  command: run
  case: smoke/aor
  doe: smoke/doe_aor
  doe_set:
    optimiser.kind: genetic
  exit: 2
  message:
  - not one of
  - optimiser.kind
- id: replicates-zero
  command: run
  case: smoke/aor
  doe: smoke/doe_aor
  doe_set:
    optimiser.replicates: 0
  exit: 2
  message:
  - must be > 0
  - replicates
- id: tolerance-negative
  command: run
  case: smoke/aor
  doe: smoke/doe_aor
  doe_set:
    tolerance: -1.0
  exit: 2
  message:
  - must be > 0
  - tolerance
- id: bounds-reversed
  command: run
  case: smoke/aor
  doe: smoke/doe_aor
  doe_set:
    parameters.mu_r.bounds:
    - 0.6
    - 0.02
  exit: 2
  message: wrong order
- id: bounds-one-number
  command: run
  case: smoke/aor
  doe: smoke/doe_aor
  doe_set:
    parameters.mu_r.bounds:
    - 0.1
  exit: 2
  message: "two finite numbers [low, high]"
- id: bounds-and-levels
  command: run
  case: smoke/aor
  doe: smoke/doe_aor
  doe_set:
    parameters.mu_r.levels:
    - 0.1
    - 0.2
  exit: 2
  message: either bounds
- id: log-bounds-zero
  command: run
  case: smoke/aor
  doe: smoke/doe_aor
  doe_set:
    parameters.mu_r.bounds:
    - 0.0
    - 0.5
    parameters.mu_r.scale: log
  exit: 2
  message: log scale needs bounds > 0
- id: start-outside-bounds
  command: run
  case: smoke/aor
  doe: smoke/doe_aor
  doe_set:
    parameters.mu_r.start: 5.0
  exit: 2
  message: outside the bounds
- id: step-negative
  command: run
  case: smoke/aor
  doe: smoke/doe_aor
  doe_set:
    parameters.mu_r.step: -0.1
  exit: 2
  message:
  - must be > 0
  - step
- id: parameter-unknown
  command: run
  case: smoke/aor
  doe: smoke/doe_aor
  doe_set:
    parameters.mu_x:
      bounds:
      - 0
      - 1
  exit: 2
  message: not a case parameter
- id: bound-end-invalid
  command: run
  case: smoke/aor
  doe: smoke/doe_aor
  doe_set:
    parameters.mu_r.bounds:
    - -0.2
    - 0.5
    parameters.mu_r.start: 0.1
  exit: 2
  message:
  - an end of its range
  - must be >= 0
- id: bound-end-geometry
  command: run
  case: smoke/aor
  doe: smoke/doe_aor
  doe_set:
    parameters:
      particles.radius_m:
        bounds:
        - 0.001
        - 0.0065
  exit: 2
  message:
  - an end of its range
  - pour region
- id: level-invalid
  command: run
  case: smoke/aor
  doe: smoke/doe_aor
  doe_set:
    parameters:
      mu_r:
        levels:
        - 0.1
        - -1.0
  exit: 2
  message:
  - an end of its range
  - must be >= 0
- id: measure-misspelled
  command: run
  case: smoke/aor
  doe: smoke/doe_aor
  doe_set:
    targets:
    - measure: angle_degs
      condition: fast_lift
      mean: 26.0
      sd: 0.5
      n: 5
  exit: 2
  message:
  - not a measure
  - did you mean 'angle_deg'
- id: measure-of-another-test
  command: run
  case: smoke/aor
  doe: smoke/doe_aor
  doe_set:
    targets:
    - measure: draught_N
      condition: fast_lift
      mean: 26.0
      sd: 0.5
      n: 5
  exit: 2
  message: not a measure of an angle_of_repose
- id: fill-density-target-without-weighing
  command: run
  case: smoke/aor
  doe: smoke/doe_aor
  doe_set:
    targets:
    - measure: fill_bulk_density_kg_m3
      mean: 1300
      sd: 15
      n: 5
  exit: 2
  message:
  - cylinder.weigh_fill
  - targets[0].measure
- id: target-unknown-condition
  command: run
  case: smoke/aor
  doe: smoke/doe_aor
  doe_set:
    targets:
    - measure: angle_deg
      condition: slow
      mean: 26.0
      sd: 0.5
      n: 5
  exit: 2
  message: unknown condition 'slow'
- id: target-without-mean
  command: run
  case: smoke/aor
  doe: smoke/doe_aor
  doe_set:
    targets:
    - measure: angle_deg
      condition: fast_lift
      sd: 0.5
      n: 5
  exit: 2
  message: needs mean and sd
- id: target-sd-negative
  command: run
  case: smoke/aor
  doe: smoke/doe_aor
  doe_set:
    targets:
    - measure: angle_deg
      condition: fast_lift
      mean: 26.0
      sd: -0.5
      n: 5
  exit: 2
  message:
  - must be > 0
  - sd
- id: target-n-zero
  command: run
  case: smoke/aor
  doe: smoke/doe_aor
  doe_set:
    targets:
    - measure: angle_deg
      condition: fast_lift
      mean: 26.0
      sd: 0.5
      n: 0
  exit: 2
  message:
  - must be > 0
  - n
- id: target-mean-text
  command: run
  case: smoke/aor
  doe: smoke/doe_aor
  doe_set:
    targets:
    - measure: angle_deg
      condition: fast_lift
      mean: high
      sd: 0.5
      n: 5
  exit: 2
  message:
  - finite number
  - mean
- id: optimiser-without-targets
  command: run
  case: smoke/aor
  doe: smoke/doe_aor
  doe_set:
    targets: __delete__
  exit: 2
  message: at least one target
- id: table-row-missing-parameter
  command: run
  case: smoke/aor
  doe: smoke/doe_aor
  doe_set:
    design:
      kind: table
      table:
      - mu_r: 0.1
      - E: 2000000.0
  exit: 2
  message: gives no value for mu_r
- id: table-row-outside-bounds
  command: run
  case: smoke/aor
  doe: smoke/doe_aor
  doe_set:
    design:
      kind: table
      table:
      - mu_r: 0.1
      - mu_r: 0.9
  exit: 2
  message:
  - design.table[1].mu_r
  - mu_r = 0.9 is outside its bounds [0.02, 0.6]
- id: table-row-fails-case-check
  command: run
  case: smoke/aor
  doe: smoke/doe_aor
  doe_set:
    design:
      kind: table
      table:
      - mu_r: 0.1
      - mu_r: 0.2
        cylinder.plate_radius_m: 0.03
  exit: 2
  message:
  - 'doe.yaml:'
  - design.table[1].cylinder.plate_radius_m
  - does not hold the
- id: table-row-not-a-level
  command: run
  case: smoke/aor
  doe: smoke/doe_aor
  doe_set:
    parameters.mu_r: {levels: [0.1, 0.2]}
    design:
      kind: table
      table:
      - mu_r: 0.15
  exit: 2
  message:
  - design.table[0].mu_r
  - is not one of its levels
- id: levels-repeated
  command: run
  case: smoke/aor
  doe: smoke/doe_aor
  doe_set:
    parameters.mu_r: {levels: [0.1, 0.2, 0.1]}
  exit: 2
  message:
  - parameters.mu_r.levels
  - levels repeat 0.1
- id: levels-repeat-off-as-false
  command: run
  case: smoke/aor
  doe: smoke/doe_aor
  doe_set:
    parameters.mu_r: {levels: ["off", false, 0.1]}
  exit: 2
  message:
  - parameters.mu_r.levels
  - levels repeat False
- id: bed-density-zero-is-no-off
  command: render
  case: smoke/sandbin
  case_set:
    bin.bed_density_kg_m3: 0
  exit: 2
  message: ["bin.bed_density_kg_m3", "must be in [100, 20000]"]
- id: campaign-seed-from-the-command-line
  command: run
  args: ["--set", "seed=7"]
  exit: 2
  message: ["seed=7", "is the campaign's to set", "replicate number as its seed", "optimiser.replicates"]
- id: campaign-seed-in-a-condition
  command: run
  doe_set:
    conditions: {lift: {particles.seed: 7}}
  exit: 2
  message: ["conditions.lift.particles.seed", "is the campaign's to set"]
- id: campaign-seed-searched
  command: run
  doe_set:
    parameters.seed: {bounds: [1, 9]}
  exit: 2
  message: ["parameters.seed", "is the campaign's to set"]
- id: campaign-np-in-set
  command: run
  doe_set:
    set: {run.np: 2}
  exit: 2
  message: ["set.run.np", "is the campaign's to set", "set np: in the doe"]
- id: table-without-rows
  command: run
  case: smoke/aor
  doe: smoke/doe_aor
  doe_set:
    design:
      kind: table
  exit: 2
  message: needs a table
- id: doe-case-missing
  command: run
  case: smoke/aor
  doe: smoke/doe_aor
  doe_set:
    case: nope.yaml
  exit: 2
  message: case file not found
- id: doe-set-unknown
  command: run
  case: smoke/aor
  doe: smoke/doe_aor
  doe_set:
    set:
      particles.colour: red
  exit: 2
  message: not a case parameter
- id: doe-set-invalid
  command: run
  case: smoke/aor
  doe: smoke/doe_aor
  doe_set:
    set:
      particles.count: -5
  exit: 2
  message: must be in
- id: doe-unknown-key
  command: run
  case: smoke/aor
  doe: smoke/doe_aor
  doe_set:
    budgit: 10
  exit: 2
  message: did you mean 'budget'
- id: validation-condition-duplicate
  command: run
  case: smoke/aor
  doe: smoke/doe_aor
  doe_set:
    validation:
      conditions:
        fast_lift: {}
  exit: 2
  message: also a fitting condition
- id: executor-unknown
  command: run
  case: smoke/aor
  doe: smoke/doe_aor
  doe_set: {}
  exit: 2
  message: choose one of local, dask
  args:
  - --executor
  - bogus
- id: params-from-missing
  command: run
  case: smoke/aor
  doe: smoke/doe_aor
  doe_set: {}
  exit: 2
  message: no such best.yaml
  args:
  - --params-from
  - '{tmp}/best.yaml'
- id: conditions-option-unknown
  command: run
  case: smoke/aor
  doe: smoke/doe_aor
  doe_set: {}
  exit: 2
  message: unknown condition
  args:
  - --conditions
  - slow
- id: case-option-bad
  command: run
  case: smoke/aor
  doe: smoke/doe_aor
  doe_set: {}
  exit: 2
  message: must be > 0
  case_set:
    particles.radius_m: -1.0
- id: recordings-empty
  command: diagnose
  case: diagnosis/case
  doe: diagnosis/doe
  recordings: ''
  exit: 2
  message: not a readable CSV
- id: recordings-header-only
  command: diagnose
  case: diagnosis/case
  doe: diagnosis/doe
  recordings: 'condition,observable,mean_N,sd_N,n

    '
  exit: 2
  message: no rows
- id: recordings-decimal-comma
  command: diagnose
  case: diagnosis/case
  doe: diagnosis/doe
  recordings: 'condition,observable,mean_N,sd_N,n

    d05,draught,"57,3",2.9,3

    '
  exit: 2
  message: decimal comma
- id: recordings-sd-negative
  command: diagnose
  case: diagnosis/case
  doe: diagnosis/doe
  recordings: 'condition,observable,mean_N,sd_N,n

    d05,draught,57.3,-2.9,3

    '
  exit: 2
  message: negative
- id: recordings-n-zero
  command: diagnose
  case: diagnosis/case
  doe: diagnosis/doe
  recordings: 'condition,observable,mean_N,sd_N,n

    d05,draught,57.3,2.9,0

    '
  exit: 2
  message: at least one measurement
- id: recordings-mean-text
  command: diagnose
  case: diagnosis/case
  doe: diagnosis/doe
  recordings: 'condition,observable,mean_N,sd_N,n

    d05,draught,high,2.9,3

    '
  exit: 2
  message: '''high'' is not a number'
- id: recordings-unknown-condition
  command: diagnose
  case: diagnosis/case
  doe: diagnosis/doe
  recordings: 'condition,observable,mean_N,sd_N,n

    d99,draught,57.3,2.9,3

    '
  exit: 2
  message: d99
- id: recordings-missing-columns
  command: diagnose
  case: diagnosis/case
  doe: diagnosis/doe
  recordings: 'condition,force

    d05,57.3

    '
  exit: 2
  message: recordings need columns
- id: recordings-trace-text
  command: diagnose
  case: diagnosis/case
  doe: diagnosis/doe
  recordings: 'condition,x_m,Fx_N

    d05,0.1,57.3

    d05,0.2,abc

    '
  exit: 2
  message: '''abc'' is not a number'
- id: tine-wider-than-bin
  command: simulate
  case: smoke/sandbin
  case_set:
    tool.kind: tine
    bin.width_m: 0.1
    particles.count: 1500
  exit: 2
  message:
  - tool mesh
  - bin.width_m
- id: recordings-outside-every-phase
  command: diagnose
  case: diagnosis/case
  doe: diagnosis/doe
  recordings: 'condition,x_m,Fx_N

    d05,0.0,1.0

    d05,0.001,1.0

    '
  exit: 2
  message:
  - ends at x_m 0.001 m
  - record the whole pass
- id: recordings-per-run-one-row
  command: diagnose
  case: diagnosis/case
  doe: diagnosis/doe
  recordings: |
    condition,seed,draught_N
    d05,1,20
  exit: 2
  message: at least two per condition
- id: recordings-per-run-unknown-column
  command: diagnose
  case: diagnosis/case
  doe: diagnosis/doe
  recordings: |
    condition,seed,draught_N,colour
    d05,1,20,red
    d05,2,21,red
  exit: 2
  message: ["column 'colour'", "neither a measure"]
- id: recordings-per-run-all-nan
  command: diagnose
  case: diagnosis/case
  doe: diagnosis/doe
  recordings: |
    condition,seed,draught_N
    d05,1,
    d05,2,
  exit: 2
  message: holds no values
- id: recordings-scalar-zero-sd-over-repeats
  command: diagnose
  case: diagnosis/case
  doe: diagnosis/doe
  recordings: |
    condition,observable,mean,sd,n
    d05,draught_N,20,0,4
  exit: 2
  message: sd 0 over several measurements
- id: recordings-angle-for-a-tool
  command: diagnose
  case: diagnosis/case
  doe: diagnosis/doe
  recordings: |
    condition,observable,mean,sd,n
    d05,angle_deg,30,1,3
  exit: 2
  message: no measure of a sandbin test
- id: recordings-pile-angle-without-unit
  command: diagnose
  case: smoke/aor
  doe: diagnosis/doe_aor
  recordings: |
    condition,observable,mean,sd,n
    fast_lift,angle,30,1,3
  exit: 2
  message: did you mean 'angle_deg'
- id: recordings-traces-for-a-pile
  command: diagnose
  case: smoke/aor
  doe: diagnosis/doe_aor
  recordings: |
    condition,x_m,Fx_N
    fast_lift,0.0,1.0
    fast_lift,0.1,1.0
  exit: 2
  message: force traces, but the doe's case is an angle_of_repose test
- id: diagnosis-unknown-setting
  command: diagnose
  case: diagnosis/case
  doe: diagnosis/doe
  doe_set:
    diagnosis: {bic_margn: 4}
  recordings: |
    condition,observable,mean,sd,n
    d05,draught_N,20,1,3
  exit: 2
  message: ["unknown diagnosis setting", "key 'diagnosis.bic_margn'"]
- id: noise-confidence-out-of-range
  command: run
  case: smoke/aor
  doe: smoke/doe_aor
  doe_set:
    optimiser.settings: {local_noise_confidence: 1.5}
  exit: 2
  message:
  - local_noise_confidence
  - optimiser.settings
- id: doe-that-runs-nothing
  command: run
  case: smoke/aor
  doe: smoke/doe_aor
  doe_set:
    design: {kind: none}
    optimiser: {kind: none}
  exit: 2
  message:
  - runs no simulation
  - design.kind
  - 'kind: table'
- id: timeout-under-the-estimate
  command: simulate
  case: smoke/aor
  case_set:
    run.timeout_s: 1
  exit: 2
  message: killed before it ends
- id: diagnose-calibrate-fixes-a-searched-parameter
  # the calibration would search mu_r and override the value, silently
  command: diagnose
  case: smoke/aor
  doe: smoke/doe_aor
  recordings: "run,seed,angle_deg\n1,1,26.1\n2,2,25.8\n"
  args: [--calibrate, --set, mu_r=0.3]
  exit: 2
  message: [mu_r=0.3, searches it as parameter 'mu_r', command line]
- id: diagnose-calibrate-reads-the-recordings-first
  # hours of calibration must not end in the CSV's error
  command: diagnose
  case: smoke/aor
  doe: smoke/doe_aor
  recordings: ''
  args: [--calibrate]
  exit: 2
  message: not a readable CSV
- id: diagnose-calibrate-held-out-unknown
  command: diagnose
  case: smoke/aor
  doe: smoke/doe_aor
  recordings: "run,seed,angle_deg\n1,1,26.1\n2,2,25.8\n"
  args: [--calibrate, --held-out, slow_lift]
  exit: 2
  message: [--held-out slow_lift, not among the recorded conditions]
- id: mirror-beds-without-a-mirror
  command: run
  case: smoke/aor
  doe: smoke/doe_aor
  args: [--mirror-beds]
  exit: 2
  message: [--mirror-beds, give --mirror DIR]
- id: case-not-utf8
  command: simulate
  case_text: "test: angle_of_repose\n# caf\u00e9 sand\nname: a\n"
  encoding: latin-1
  exit: 2
  message: ["case.yaml:2", "not UTF-8", "save the file as UTF-8"]
- id: case-python-tag
  command: simulate
  case_text: "test: angle_of_repose\nname: !!python/object:os.system smoke\n"
  exit: 2
  message: ["case.yaml:2", "is not supported"]
- id: case-custom-tag
  command: simulate
  case_text: "test: angle_of_repose\nparticles:\n  count: !custom 1200\n"
  exit: 2
  message: ["case.yaml:3", "'!custom' is not supported"]
- id: case-shipped-name-typo
  command: simulate
  replace_case: smoke/aorr
  exit: 2
  message: ["nor a shipped case", "did you mean smoke/aor"]
- id: case-is-a-folder
  command: simulate
  replace_case: "{tmp}"
  exit: 2
  message: is a folder, not a file
- id: doe-case-shipped-name-typo
  command: run
  doe_text: "case: smoke/sandbinn\nparameters: {mu_s: {bounds: [0.3, 0.6]}}\ntargets: [{measure: draught_N, mean: 10, sd: 1}]\n"
  exit: 2
  message: ["key 'case'", "did you mean smoke/sandbin"]
- id: design-seed-negative
  command: run
  doe_set:
    design.seed: -1
  exit: 2
  message: design.seed
- id: trace-empty
  command: run
  case: smoke/sandbin
  files: {trace.csv: ""}
  doe_text: "case: case.yaml\nparameters: {mu_s: {bounds: [0.3, 0.6]}}\ntargets: [{measure: draught_N, trace: trace.csv}]\n"
  exit: 2
  message: ["targets[0].trace", "not a readable CSV (it is empty)"]
- id: trace-non-numeric
  command: run
  case: smoke/sandbin
  files: {trace.csv: "x_m,Fx_N\n0.1,2\n0.2,abc\n"}
  doe_text: "case: case.yaml\nparameters: {mu_s: {bounds: [0.3, 0.6]}}\ntargets: [{measure: draught_N, trace: trace.csv}]\n"
  exit: 2
  message: ["trace.csv:3", "'abc' is not a finite number"]
- id: trace-flat
  command: run
  case: smoke/sandbin
  files: {trace.csv: "x_m,Fx_N\n0.05,2\n0.1,2\n0.15,2\n"}
  doe_text: "case: case.yaml\nparameters: {mu_s: {bounds: [0.3, 0.6]}}\ntargets: [{measure: draught_N, trace: trace.csv}]\n"
  exit: 2
  message: ["targets[0].sd", "flat in window_m (sd 0)"]
- id: trace-window-outside
  command: run
  case: smoke/sandbin
  files: {trace.csv: "x_m,Fx_N\n0.01,1\n0.1,2\n0.19,3\n"}
  doe_text: "case: case.yaml\nparameters: {mu_s: {bounds: [0.3, 0.6]}}\ntargets: [{measure: draught_N, trace: trace.csv, window_m: [1.0, 2.0]}]\n"
  exit: 2
  message: ["targets[0].window_m", "covers x_m 0.01-0.19"]
- id: target-without-condition-among-several
  command: run
  doe_set:
    conditions: {fast: {}, slow: {cylinder.lift_speed_m_s: 0.02}}
    targets: [{measure: angle_deg, mean: 26.0, sd: 0.5}]
  exit: 2
  message: ["targets[0].condition", "fast, slow"]
- id: target-twice
  command: run
  doe_set:
    targets: [{measure: angle_deg, condition: fast_lift, mean: 26.0, sd: 0.5}, {measure: angle_deg, condition: fast_lift, mean: 30.0, sd: 0.5}]
  exit: 2
  message: ["targets[1]", "targets[0] already targets angle_deg in condition fast_lift"]
- id: contact-load-nan
  command: contact
  args: ["--load-N", "nan"]
  exit: 2
  message: --load-N nan
- id: simulate-np-beyond-cores
  command: simulate
  args: ["--np", "5000"]
  exit: 2
  message: ["--np 5000", "more MPI ranks than this machine"]
- id: run-scheduler-without-dask
  command: run
  args: ["--scheduler", "tcp://127.0.0.1:8786"]
  exit: 2
  message: give --executor dask too
- id: run-mirror-is-a-file
  command: run
  touch: [mirrorfile]
  args: ["--mirror", "{tmp}/mirrorfile"]
  exit: 2
  message: ["--mirror", "is a file"]
- id: run-mirror-inside-out
  command: run
  args: ["--mirror", "{tmp}/out/mirror"]
  exit: 2
  message: ["--mirror", "inside it"]
- id: run-mirror-not-writable
  command: run
  args: ["--mirror", "/proc/calib-mirror"]
  exit: 2
  message: ["--mirror /proc/calib-mirror", "nothing can be written under /proc", "a folder you can write"]
- id: run-mirror-under-a-file
  command: run
  touch: [mirrorfile]
  args: ["--mirror", "{tmp}/mirrorfile/sub"]
  exit: 2
  message: ["--mirror", "nothing can be written under"]
- id: params-from-a-campaign-without-a-point
  command: run
  files: {earlier/best.yaml: "campaign: smoke-aor-mu_r\ndeclared: false\n"}
  args: ["--params-from", "{tmp}/earlier/best.yaml"]
  exit: 2
  message: ["reached no best point", "calib status"]
- id: status-store-not-sqlite
  command: status
  files: {camp/campaign.sqlite: "hello"}
  args: ["{tmp}/camp"]
  exit: 2
  message: not a calib store (not an SQLite file)
- id: status-given-a-file
  command: status
  args: ["{tmp}/case.yaml"]
  exit: 2
  message: ["case.yaml: is a file", "give the campaign's folder"]
- id: report-store-not-sqlite
  command: report
  files: {camp/campaign.sqlite: "hello"}
  args: ["{tmp}/camp"]
  exit: 2
  message: not a calib store
- id: stop-no-store
  command: stop
  args: ["{tmp}/nowhere"]
  exit: 2
  message: no campaign store here
- id: paper-out-is-a-folder
  command: paper
  args: ["kure2021", "{tmp}/nowhere", "--out", "{tmp}"]
  exit: 2
  message: ["--out", "is a directory"]
- id: surrogate-setting-negative
  command: run
  doe_set:
    optimiser.settings: {declare_band_fraction: -3}
  exit: 2
  message: ["key 'optimiser.settings.declare_band_fraction'", "declare_band_fraction: -3 must be > 0"]
- id: surrogate-setting-misspelt
  command: run
  doe_set:
    optimiser.settings: {declare_band_fractoin: 0.5}
  exit: 2
  message: ["key 'optimiser.settings.declare_band_fractoin'", "did you mean 'declare_band_fraction'"]
- id: run-diagnosis-setting-misspelt
  command: run
  doe_set:
    diagnosis: {bic_margn: 6}
  exit: 2
  message: ["diagnosis.bic_margn", "did you mean 'bic_margin'"]
- id: surrogate-probability-above-one
  command: run
  doe_set:
    optimiser.settings: {verify_power: 2.0}
  exit: 2
  message: verify_power
- id: budget-below-one-point
  command: run
  doe_set:
    conditions: {fast_lift: {}, slow: {cylinder.lift_speed_m_s: 0.02}}
    targets: [{measure: angle_deg, condition: fast_lift, mean: 26.0, sd: 0.5}]
    budget: 1
  exit: 2
  message: ["key 'budget'", "cannot run one point", "give at least 2"]
- id: optimiser-without-parameters
  command: run
  doe_set:
    parameters: {}
  exit: 2
  message: ["key 'parameters'", "searches parameters, and none is given"]
- id: parameter-changes-no-deck
  command: run
  doe_set:
    parameters: {Y: {bounds: [1.0e+6, 5.0e+6]}}
  exit: 2
  message: ["parameters.Y", "renders the same LIGGGHTS decks"]
- id: window-past-travel
  command: simulate
  case: smoke/sandbin
  case_set:
    measure.window_m: [0.08, 5.0]
  exit: 2
  message: ["measure.window_m", "not within the tool's travel"]
- id: window-and-active-length
  command: simulate
  case: smoke/sandbin
  case_set:
    measure.window_m: [0.08, 0.15]
    measure.active_length_m: 0.1
  exit: 2
  message: both given
- id: active-length-negative
  command: simulate
  case: smoke/sandbin
  case_set:
    measure.active_length_m: -0.1
  exit: 2
  message: measure.active_length_m
- id: samples-too-sparse
  command: simulate
  case: smoke/sandbin
  case_set:
    tool.sample_every_s: 100
  exit: 2
  message: ["tool.sample_every_s", "force samples"]
- id: aor-plate-smaller-than-cylinder
  command: simulate
  case_set:
    cylinder.plate_radius_m: 0.01
  exit: 2
  message: ["cylinder.plate_radius_m", "does not hold"]
- id: aor-pour-above-cylinder
  command: simulate
  case_set:
    cylinder.fill_height_m: 0.5
    cylinder.height_m: 0.2
  exit: 2
  message: ["cylinder.fill_height_m", "above the cylinder"]
- id: conditions-empty-name
  command: run
  args: ["--conditions", ",,"]
  exit: 2
  message: ["--conditions", "none of them empty"]
- id: diagnose-jobs-zero
  command: diagnose
  case: diagnosis/case
  doe: diagnosis/doe
  args: ["--jobs", "0"]
  recordings: |
    condition,observable,mean,sd,n
    d05,draught_N,20,1,3
  exit: 2
  message: --jobs 0
- id: simulate-set-named-as-given
  command: simulate
  args: ["--set", "mu_r=-1"]
  exit: 2
  message: ["--set mu_r=-1, given on the command line", "must be >= 0"]
- id: set-overridden-by-every-condition
  command: run
  doe_set:
    conditions: {fast_lift: {cylinder.lift_speed_m_s: 0.05}}
  args: ["--set", "cylinder.lift_speed_m_s=0.02"]
  exit: 2
  message: ["every condition sets cylinder.lift_speed_m_s itself", "would change no run"]
- id: aor-case-with-a-tool
  command: simulate
  case_set:
    tool: {depth_m: 0.1}
  exit: 2
  message: ["key 'tool'", "angle_of_repose test does not use the tool section"]
- id: sandbin-set-on-the-cylinder
  command: simulate
  case: smoke/sandbin
  args: ["--set", "cylinder.lift_speed_m_s=0.02"]
  exit: 2
  message: sandbin test does not use the cylinder section
- id: run-out-is-a-file
  command: run
  touch: [taken]
  args: ["--out", "{tmp}/taken"]
  exit: 2
  message: ["--out", "is a file"]
- id: diagnose-recordings-a-folder
  command: diagnose
  case: diagnosis/case
  doe: diagnosis/doe
  recordings: ""
  args: ["--measured", "{tmp}"]
  exit: 2
  message: is a folder; give the recordings CSV file
- id: psd-spread-one
  command: render
  case: smoke/aor
  case_set: {}
  exit: 2
  message: ["psd_spread=1", "must be in [0, 0.9)"]
  args: [--set, psd_spread=1]
- id: psd-spread-off
  command: render
  case: smoke/aor
  case_set: {}
  exit: 2
  message: ["psd_spread=off", "expected a finite number"]
  args: [--set, psd_spread=off]
- id: tool-buried
  command: render
  case: smoke/sandbin
  case_set:
    tool.height_m: 0.05
    tool.depth_m: 0.08
  exit: 2
  message: ["0.05 m tall and goes 0.08 m deep", "tool buried", "tool.depth_m"]
- id: tool-smaller-than-a-particle
  command: render
  case: smoke/sandbin
  case_set:
    tool.width_m: 0.001
    tool.thickness_m: 0.001
    tool.height_m: 0.0012
    tool.depth_m: 0.001
  exit: 2
  message: ["smaller than one particle"]
- id: doe-set-overridden-by-every-condition
  command: run
  doe_set:
    set: {particles.count: 1200, cylinder.lift_speed_m_s: 0.02}
    conditions: {fast_lift: {cylinder.lift_speed_m_s: 0.05}}
  exit: 2
  message: ["key 'set.cylinder.lift_speed_m_s'", "changes no run", "every condition sets cylinder.lift_speed_m_s itself"]
# found by an outside review on 2026-12-24: each said the wrong key or line, or was taken
- id: fill-friction-out-of-range-named-as-itself
  command: render
  case: smoke/sandbin
  case_set:
    bin.fill_friction: 7.0
  exit: 2
  message: ["key 'bin.fill_friction'", "must be at most 5"]
- id: rolling-friction-empty
  command: render
  case: smoke/aor
  case_set:
    sand_tool.rolling_friction: null
  exit: 2
  message: ["sand_tool.rolling_friction", "has no value: state one (or off)"]
- id: stl-file-on-a-built-in-tool
  command: render
  case: smoke/sandbin
  case_set:
    tool.file: my.stl
  exit: 2
  message: ["key 'tool.file'", "set tool.kind: stl to use the mesh"]
- id: rotate-deg-boolean
  command: render
  case: smoke/sandbin
  case_set:
    tool.kind: stl
    tool.file: my.stl
    tool.rotate_deg: [0, 0, true]
  exit: 2
  message: ["tool.rotate_deg", "expected [rx, ry, rz] in degrees"]
- id: bin-pour-above-the-box
  command: render
  case: smoke/sandbin
  case_set:
    bin.fill_height_m: 10.0
  exit: 2
  message: ["bin.fill_height_m", "is above the box's"]
- id: stiffness-ratio-huge
  command: render
  case: smoke/aor
  case_set:
    contact.law: liggghts
    contact.stiffness_ratio: 1.0e+30
  exit: 2
  message: ["contact.stiffness_ratio", "must be in [1, 10000]"]
- id: bed-density-implausible
  command: render
  case: smoke/sandbin
  case_set:
    bin.bed_density_kg_m3: 1.0
  exit: 2
  message: ["bin.bed_density_kg_m3", "is it in g/cm3?"]
- id: set-twice-with-two-values
  command: render
  case: smoke/aor
  args: ["--set", "mu_s=0.5", "--set", "mu_s=0.6"]
  exit: 2
  message: "--set mu_s is given twice, as 0.5 and 0.6"
- id: set-the-test
  command: render
  case: smoke/sandbin
  args: ["--set", "test=plough"]
  exit: 2
  message: "the test cannot be changed from sandbin to 'plough'"
- id: searched-range-middle-blamed-on-its-parameter
  command: run
  case: smoke/aor
  doe_set:
    parameters: {particles.radius_m: {bounds: [0.001, 0.02]}}
  exit: 2
  message: ["key 'parameters.particles.radius_m'", "at the middle of the searched range (particles.radius_m 0.0105)"]
- id: target-angle-out-of-range
  command: run
  case: smoke/aor
  doe_set:
    targets: [{measure: angle_deg, condition: fast_lift, mean: 260.0, sd: 0.5, n: 5}]
  exit: 2
  message: ["targets[0].mean", "angle_deg 260 cannot be measured"]
- id: recordings-line-after-a-blank-row
  command: diagnose
  case: diagnosis/case
  doe: diagnosis/doe
  recordings: "condition,observable,mean_N,sd_N,n\nd05,draught,40,2,3\n\nd07,draught,abc,2,3\n"
  exit: 2
  message: ["recordings.csv:4", "'abc' is not a number"]
- id: recordings-negative-draught
  command: diagnose
  case: diagnosis/case
  doe: diagnosis/doe
  recordings: "condition,observable,mean_N,sd_N,n\nd05,draught,-40,2,3\n"
  exit: 2
  message: ["recordings.csv:2", "draught_N -40 cannot be measured"]
- id: diagnose-replicates-too-many
  command: diagnose
  case: diagnosis/case
  doe: diagnosis/doe
  recordings: "condition,observable,mean_N,sd_N,n\nd05,draught,40,2,3\n"
  args: ["--replicates", "100000"]
  exit: 2
  message: "--replicates 100000: must be 2-499"
- id: diagnose-replicates-one
  command: diagnose
  case: diagnosis/case
  doe: diagnosis/doe
  recordings: "condition,observable,mean_N,sd_N,n\nd05,draught,40,2,3\n"
  args: ["--replicates", "1"]
  exit: 2
  message: ["--replicates 1: must be 2-499", "at least 2 seeds"]
- id: parameter-given-a-value
  command: run
  case: smoke/aor
  doe_set:
    parameters: {mu_r: 0.3}
  exit: 2
  message: ["key 'parameters.mu_r'", "a fixed value goes under set:"]
- id: parameter-bound-nan
  command: run
  case: smoke/aor
  doe_text: "case: case.yaml\nparameters: {mu_r: {bounds: [.nan, 0.6]}}\nconditions: {fast_lift: {}}\ntargets: [{measure: angle_deg, condition: fast_lift, mean: 26.0, sd: 0.5, n: 5}]\n"
  exit: 2
  message: ["parameters.mu_r.bounds", "two finite numbers"]
- id: max-verify-below-verify
  command: run
  case: smoke/aor
  doe_set:
    optimiser.max_verify_replicates: 2
    optimiser.verify_replicates: 3
  exit: 2
  message: ["optimiser.max_verify_replicates", "is below verify_replicates 3"]
- id: candidates-twice
  command: diagnose
  case: diagnosis/case
  doe: diagnosis/doe
  recordings: "condition,observable,mean_N,sd_N,n\nd05,draught,40,2,3\n"
  args: ["--candidates", "cohesion,cohesion"]
  exit: 2
  message: "cohesion given twice"
- id: recordings-line-after-a-leading-blank-line
  command: diagnose
  case: diagnosis/case
  doe: diagnosis/doe
  recordings: "\ncondition,observable,mean_N,sd_N,n\nd05,draught,40,2,3\n\nd07,draught,abc,2,3\n"
  exit: 2
  message: ["recordings.csv:5", "'abc' is not a number"]
- id: condition-empties-a-required-key
  command: run
  case: smoke/aor
  doe_set:
    conditions: {fast_lift: {sand_tool.rolling_friction: null}}
  exit: 2
  message: ["has no value: state one (or off)", "in this run sand_tool.rolling_friction None"]
- id: store-path-is-a-folder
  command: run
  case: smoke/aor
  files: {out/campaign.sqlite/x: ""}
  exit: 2
  message: "a folder (or another thing than a file) where a campaign's store"
- id: status-of-a-store-path-that-is-a-folder
  command: status
  case: smoke/aor
  files: {c/campaign.sqlite/x: ""}
  args: ["{tmp}/c"]
  exit: 2
  message: "a folder (or another thing than a file) where a campaign's store"
- id: recordings-empty-condition
  command: diagnose
  case: diagnosis/case
  doe: diagnosis/doe
  recordings: "condition,observable,mean_N,sd_N,n\nd05,draught,40,2,3\n,draught,41,2,3\n"
  exit: 2
  message: ["recordings.csv:3", "empty value: name the row's condition"]
- id: factorial-of-one-level
  command: run
  case: smoke/aor
  doe_set:
    design: {kind: factorial, levels: 1}
  exit: 2
  message: ["design.levels", "must be >= 2"]
- id: recordings-scalar-unknown-column
  command: diagnose
  case: diagnosis/case
  doe: diagnosis/doe
  recordings: "condition,observable,mean_N,sd_N,n,stdev\nd05,draught,40,2,3,1\n"
  exit: 2
  message: ["column 'stdev' is not one a scalar table has", "recordings.csv:1"]
- id: out-empty
  command: render
  case: smoke/aor
  args: [--out, '']
  exit: 2
  message:
  - --out
  - is empty
- id: mirror-empty
  command: run
  case: smoke/aor
  doe: smoke/doe_aor
  args: [--mirror, '', --dry-run]
  exit: 2
  message:
  - --mirror
  - is empty
- id: out-a-file
  command: render
  case: smoke/aor
  touch: [afile]
  args: [--out, '{tmp}/afile']
  exit: 2
  message: afile is a file
- id: vtk-frames-too-dense
  command: render
  case: smoke/aor
  case_set:
    run.vtk_every_s: 1.0e-06
  exit: 2
  message:
  - run.vtk_every_s
  - ParaView frames
  - at least 0.00026 s
- id: plate-radius-a-unit-slip
  command: render
  case: smoke/aor
  case_set:
    cylinder.plate_radius_m: 2000
  exit: 2
  message:
  - cylinder.plate_radius_m
  - cylinder diameters
- id: design-table-under-lhs
  command: run
  case: smoke/aor
  doe: smoke/doe_aor
  doe_set:
    design:
      kind: lhs
      runs: 4
      table:
      - mu_r: 0.1
  exit: 2
  message:
  - design.table
  - design kind lhs does not read table (it is read by kind table)
- id: design-runs-under-factorial
  command: run
  case: smoke/aor
  doe: smoke/doe_aor
  doe_set:
    design:
      kind: factorial
      runs: 4
  exit: 2
  message:
  - design.runs
  - read by kind lhs or sobol
- id: step-wider-than-range
  command: run
  case: smoke/aor
  doe: smoke/doe_aor
  doe_set:
    parameters.mu_r.step: 1.0
  exit: 2
  message:
  - parameters.mu_r.step
  - not narrower than the range
- id: step-on-levels
  command: run
  case: smoke/aor
  doe: smoke/doe_aor
  doe_set:
    parameters.mu_r: {levels: [0.1, 0.2], step: 0.1}
  exit: 2
  message:
  - parameters.mu_r.step
  - step applies to bounds
- id: recordings-trace-column-typo
  command: diagnose
  case: diagnosis/case
  doe: diagnosis/doe
  recordings: |
    condition,x_m,Fx_N,Fz
    d05,0.1,57.3,-3.0
    d05,0.2,57.1,-3.1
  exit: 2
  message:
  - column 'Fz' is not one a force trace has
  - Fz_N
- id: recordings-trace-x-and-t-disagree
  command: diagnose
  case: diagnosis/case
  doe: diagnosis/doe
  recordings: |
    condition,x_m,t_s,Fx_N
    d05,0.1,40.0,57.3
    d05,0.2,80.0,57.1
    d05,0.3,120.0,57.2
  exit: 2
  message:
  - x_m and t_s of condition d05 disagree
- id: candidates-of-another-test
  command: diagnose
  case: diagnosis/case
  doe: diagnosis/doe
  recordings: "condition,observable,mean_N,sd_N,n\nd05,draught,40,2,3\n"
  args: ["--candidates", "cohesion,particle_density"]
  exit: 2
  message: ["particle_density is for angle_of_repose tests", "a sandbin test; for it: cohesion"]
- id: contact-key-of-another-law
  command: render
  case: smoke/sandbin
  case_set:
    contact.stiffness_ratio: 3.0
  exit: 2
  message:
  - key 'contact.stiffness_ratio'
  - read by contact.law liggghts only, and this case's is rocky
- id: yield-strength-under-rocky
  command: render
  case: smoke/aor
  case_set:
    contact.yield_strength_Pa: 2.0e6
  exit: 2
  message: ["contact.yield_strength_Pa is read by contact.law edem only", "set contact.law: edem"]
- id: tool-key-of-another-kind
  command: render
  case: smoke/sandbin
  case_set:
    tool.wing: 2
  exit: 2
  message: ["key 'tool.wing'", "read by tool.kind tine only, and this case's is box", "set tool.kind: tine"]
- id: radius-in-millimetres
  command: render
  case: smoke/aor
  case_set:
    particles.radius_m: 4
  exit: 2
  message: ["particles.radius_m", "is the case in millimetres?"]
- id: tool-speed-strikes-through
  command: render
  case: smoke/sandbin
  case_set:
    tool.speed_m_s: 1000
    tool.sample_every_s: 1.0e-06
  exit: 2
  message: ["key 'tool.speed_m_s'", "moves the tool 48 mm a time step", "at most 8.33 m/s"]
- id: lift-speed-strikes-through
  command: render
  case: smoke/aor
  case_set:
    cylinder.lift_speed_m_s: 50
  exit: 2
  message: ["cylinder.lift_speed_m_s", "is it in mm/s?"]
- id: recordings-angle-in-radians
  command: diagnose
  case: smoke/aor
  doe: diagnosis/doe_aor
  recordings: "run,angle_deg\n1,0.52\n2,0.51\n"
  exit: 2
  message: ["angle_deg 0.52 cannot be measured", "is it in radians?"]
- id: target-pile-height-in-mm
  command: run
  case: smoke/aor
  doe: smoke/doe_aor
  doe_set:
    targets:
    - {measure: pile_height_m, condition: fast_lift, mean: 52, sd: 1}
  exit: 2
  message: ["pile_height_m 52 cannot be measured", "is it in mm?"]
- id: doe-case-is-a-folder
  command: run
  case: smoke/aor
  doe: smoke/doe_aor
  files:
    sub/aor.yaml: "test: angle_of_repose\n"
  doe_set:
    case: sub
  exit: 2
  message: ["key 'case'", "is a folder", "it holds aor.yaml"]
- id: fill-shorter-than-the-fall
  command: render
  case: smoke/sandbin
  case_set:
    bin.fill_s: 0.01
  exit: 2
  message: ["key 'bin.fill_s'", "under 0.5 x the 0.27 s a sphere takes to fall"]
- id: recordings-semicolon-separated
  command: diagnose
  case: diagnosis/case
  doe: diagnosis/doe
  recordings: "condition;observable;mean_N;sd_N;n\nd05;draught;40;2;3\n"
  exit: 2
  message: ["separated by semicolons", "calib reads commas"]
# found by an outside probe on 2026-12-25: each crashed, hung, or ran a wrong value
- id: yaml-alias-bomb
  command: render
  case_text: 'test: angle_of_repose

    a0: &a0 [x,x,x,x,x,x,x,x,x,x]

    a1: &a1 [*a0,*a0,*a0,*a0,*a0,*a0,*a0,*a0,*a0,*a0]

    a2: &a2 [*a1,*a1,*a1,*a1,*a1,*a1,*a1,*a1,*a1,*a1]

    a3: &a3 [*a2,*a2,*a2,*a2,*a2,*a2,*a2,*a2,*a2,*a2]

    a4: &a4 [*a3,*a3,*a3,*a3,*a3,*a3,*a3,*a3,*a3,*a3]

    a5: &a5 [*a4,*a4,*a4,*a4,*a4,*a4,*a4,*a4,*a4,*a4]

    a6: &a6 [*a5,*a5,*a5,*a5,*a5,*a5,*a5,*a5,*a5,*a5]

    '
  exit: 2
  message:
  - 'case.yaml:'
  - expands to more than 200000 values
- id: yaml-alias-in-its-own-anchor
  command: render
  case_text: 'test: angle_of_repose

    description: &a [*a]

    '
  exit: 2
  message:
  - case.yaml:2
  - an alias inside its own anchor
- id: radius-far-too-small
  command: render
  case: smoke/sandbin
  case_set:
    particles.radius_m: 1.0e-300
  exit: 2
  message:
  - particles.radius_m
  - must be at least 1e-05 m
- id: restitution-far-too-small
  command: render
  case: smoke/sandbin
  case_set:
    sand_sand.restitution: 1.0e-300
  exit: 2
  message:
  - sand_sand.restitution
  - must be in [0.01, 1]
- id: cohesion-absurd
  command: render
  case: smoke/sandbin
  case_set:
    sand_sand.cohesion_J_m3: 1.0e+300
  exit: 2
  message:
  - sand_sand.cohesion_J_m3
  - must be in [0, 1e+08] J/m3
- id: characteristic-velocity-absurd
  command: render
  case: smoke/sandbin
  case_set:
    contact.law: liggghts
    contact.characteristic_velocity_m_s: 1.0e+300
  exit: 2
  message:
  - contact.characteristic_velocity_m_s
  - must be in [0.001, 100] m/s
- id: yield-strength-absurd
  command: render
  case: smoke/sandbin
  case_set:
    contact.law: edem
    contact.yield_strength_Pa: 1.0e-300
  exit: 2
  message:
  - contact.yield_strength_Pa
  - must be in [1000, 1e+11] Pa
- id: adhesion-stiffness-absurd
  command: render
  case: smoke/sandbin
  case_set:
    contact.law: liggghts
    contact.adhesion_stiffness: 1.0e+300
  exit: 2
  message:
  - contact.adhesion_stiffness
  - must be in [0, 100]
- id: stl-scale-absurd
  command: render
  case: smoke/sandbin
  case_set:
    tool.scale: 1.0e+300
  exit: 2
  message:
  - tool.scale
  - must be in [1e-06, 1000]
- id: params-from-best-yaml-key-twice
  command: run
  files:
    prev/best.yaml: "parameters: {mu_s: 0.5}\nparameters: {mu_s: 0.6}\n"
  args: ["--params-from", "{tmp}/prev/best.yaml"]
  exit: 2
  message: ["best.yaml:2", "duplicate key"]
- id: condition-name-empty
  command: run
  doe_set:
    conditions: {"": {}}
  exit: 2
  message: ["condition name ''", "is empty"]
- id: target-name-with-a-line-break
  command: run
  doe_set:
    targets: [{name: "a\nb", measure: angle_deg, condition: fast_lift, mean: 30, sd: 1, n: 3}]
  exit: 2
  message: ["name", "may hold only letters"]
- id: yaml-nul-byte
  command: render
  case_text: "test: angle_of_repose\ndescription: a\0b\n"
  exit: 2
  message: ["case.yaml:2", "control character (0x00)"]
- id: campaign-seed-in-a-validation-condition
  command: run
  doe_set:
    validation: {conditions: {check: {particles.seed: 4}}}
  exit: 2
  message: ["validation.conditions.check.particles.seed", "is the campaign's to set"]
