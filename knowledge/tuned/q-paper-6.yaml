# Parameters found by cogarch tune; apply them with --params FILE (run, compare, sweep).
agents:
  q:
    bins: 2
    readings: availability
    pain_bins: null
    alpha: 0.7423146035079514
    discount: 0.814482474290407
    explore_fraction: 0.20034843599964422
    initial_q: null
tuned:
  agent: q
  scenario: paper-6
  mode: graded
  steps: 20000
  seeds:
  - 1001
  - 1002
  - 1003
  - 1004
  - 1005
  sampler_seed: 2906
  trial: 426
  value: 0.053763
  objective: mean tail pain over the tuning seeds
  completed: 60
  chosen: best of the first 60 completed trials (trial-number order)
