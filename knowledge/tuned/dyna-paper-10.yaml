# Parameters found by cogarch tune; apply them with --params FILE (run, compare, sweep).
agents:
  dyna:
    bins: 2
    readings: all
    pain_bins: null
    discount: 0.7457702727216856
    explore_fraction: 0.4718355192734408
    initial_q: null
    planning_steps: 29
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
  trial: 32
  value: 0.335783
  objective: mean tail pain over the tuning seeds
  completed: 19
  chosen: best of the first 19 completed trials (trial-number order)
