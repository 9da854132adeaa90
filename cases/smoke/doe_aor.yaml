# Annotated example campaign: calibrate rolling resistance so that the smoke pile
# (fast lift, coarse particles) reaches a target angle. Run:  calib run cases/smoke/doe_aor.yaml
name: smoke-aor-mu_r
case: aor.yaml                 # the case file, relative to this one (or a shipped case name)
set:                           # fixed changes to the case for this campaign
  particles.count: 1200
parameters:                    # what to search: bounds (linear or log) or discrete levels
  mu_r:                        # alias of sand_sand.rolling_friction
    bounds: [0.02, 0.6]
    scale: linear
    start: 0.14                # where trial-and-error starts
    step: 0.1
conditions:                    # each condition is a set of case overrides; one is enough
  fast_lift: {}
targets:                       # measured values: mean, sd and number of repeats
  - measure: angle_deg
    condition: fast_lift
    mean: 26.0
    sd: 0.5
    n: 5
    tolerance: 2.0             # declare when the verified mean is within +-2 deg (an equivalence test)
design:                        # runs before the optimiser: none, table, factorial, lhs, sobol, oat
  kind: lhs
  runs: 4
  seed: 0
optimiser:
  kind: surrogate              # none, trial_and_error or surrogate (noise-aware Gaussian process)
  replicates: 1                # seeds per point the optimiser asks for
  verify_replicates: 3         # fresh seeds at the declared point before it is trusted
  seed: 0
budget: 16                     # at most this many simulations (replicates included)
tolerance: 2.0                 # k: margin k x sd unless a target states one; search band sqrt(margin^2 + k^2 sd_sim^2/n)
jobs: 2                        # simulations at once (this machine has 2 cores)
np: 1                          # MPI ranks per simulation
