# Parameters found by cogarch tune; apply them with --params FILE (run, compare, sweep).
agents:
  q:
    bins: 2
    readings: all
    pain_bins: 4
    alpha: 0.14982612297937106
    discount: 0.951509239154663
    explore_fraction: 0.5437085715963562
    initial_q: null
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
  sampler_seed: 1859464272
  trial: 492
  value: 0.592157
  objective: mean tail pain over the tuning seeds
  completed: 128
  chosen: best of the first 128 completed trials (the study's sequence)
