# Parameters found by cogarch tune; apply them with --params FILE (run, compare, sweep).
agents:
  q:
    bins: 6
    readings: pains
    pain_bins: null
    alpha: 0.982533279582884
    discount: 0.7830672917732632
    explore_fraction: 0.1562070840343299
    initial_q: 0.0
tuned:
  agent: q
  scenario: paper-10
  mode: graded
  steps: 30000
  seeds:
  - 1001
  - 1002
  - 1003
  - 1004
  - 1005
  sampler_seed: 2910
  trial: 351
  value: 0.733876
  objective: mean tail pain over the tuning seeds
  completed: 38
  chosen: best of the first 38 completed trials (trial-number order)
