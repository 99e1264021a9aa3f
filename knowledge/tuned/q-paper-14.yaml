# Parameters found by cogarch tune; apply them with --params FILE (run, compare, sweep).
agents:
  q:
    alpha: 0.7304555623934004
    bins: 2
    discount: 0.9296391403516849
    explore_fraction: 0.3740601556157883
    initial_q: null
    pain_bins: null
    readings: all
tuned:
  agent: q
  scenario: paper-14
  mode: graded
  steps: 40000
  seeds:
  - 1001
  - 1002
  - 1003
  - 1004
  - 1005
  sampler_seed: 1773725769
  trial: 70
  value: 0.705807
  objective: mean tail pain over the tuning seeds
  trials: 52
  pruned: 107
  runs: 64
  chosen: best of the trials a study of 64 trials' worth of runs runs (the study's
    sequence; a pruned trial counts its share)
