# Parameters found by cogarch tune; apply them with --params FILE (run, compare, sweep).
agents:
  q:
    bins: 2
    readings: availability
    pain_bins: 3
    alpha: 0.5604932213318137
    discount: 0.5169101641009956
    explore_fraction: 0.14196313042155986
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
  sampler_seed: 1245944247
  trial: 677
  value: 0.051658
  objective: mean tail pain over the tuning seeds
  completed: 128
  chosen: best of the first 128 completed trials (the study's sequence)
