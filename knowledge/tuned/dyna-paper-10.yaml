# Parameters found by cogarch tune; apply them with --params FILE (run, compare, sweep).
agents:
  dyna:
    bins: 2
    readings: all
    pain_bins: 2
    discount: 0.7867059648835747
    explore_fraction: 0.15144434721024413
    initial_q: null
    planning_steps: 26
tuned:
  agent: dyna
  scenario: paper-10
  mode: graded
  steps: 30000
  seeds:
  - 1001
  - 1002
  - 1003
  - 1004
  - 1005
  sampler_seed: 2810
  trial: 69
  value: 0.2681
  objective: mean tail pain over the tuning seeds
  completed: 30
  chosen: best of the first 30 completed trials (trial-number order)
