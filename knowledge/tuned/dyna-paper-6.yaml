# Parameters found by cogarch tune; apply them with --params FILE (run, compare, sweep).
agents:
  dyna:
    bins: 2
    readings: all
    pain_bins: 4
    discount: 0.8266776587561847
    explore_fraction: 0.6049467334983297
    initial_q: null
    planning_steps: 22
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
  trial: 68
  value: 0.052198
  objective: mean tail pain over the tuning seeds
  completed: 32
  chosen: best of the first 32 completed trials (trial-number order)
