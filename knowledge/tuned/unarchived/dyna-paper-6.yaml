# Parameters found by cogarch tune; apply them with --params FILE (run, compare, sweep).
agents:
  dyna:
    bins: 2
    readings: all
    pain_bins: 4
    discount: 0.9147415476325503
    explore_fraction: 0.5726697589716194
    initial_q: null
    planning_steps: 24
tuned:
  agent: dyna
  scenario: paper-6
  mode: graded
  steps: 20000
  seeds:
  - 1001
  - 1002
  - 1003
  - 1004
  - 1005
  sampler_seed: 2806
  trial: 82
  value: 0.051393
  objective: mean tail pain over the tuning seeds
  completed: 54
  chosen: best of the first 54 completed trials (trial-number order)
