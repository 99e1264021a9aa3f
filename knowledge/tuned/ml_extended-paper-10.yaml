# Parameters found by cogarch tune; apply them with --params FILE (run, compare, sweep).
agents:
  ml:
    abstract_threshold: 0.483766821341757
    bias_scale: 18.73855263939612
    difficulty_weight: 1.8531293257661494
    eta: 0.08669240885479819
    eta_failure: 0.08365797431824026
    initial_weight: 0.7620122916878188
    scarce: 0.6574106559092209
tuned:
  agent: ml@extended
  scenario: paper-10
  mode: graded
  steps: 30000
  seeds:
  - 1001
  - 1002
  - 1003
  - 1004
  - 1005
  sampler_seed: 976415536
  trial: 34
  value: 0.042998
  objective: mean tail pain over the tuning seeds
  trials: 56
  pruned: 68
  runs: 64
  chosen: best of the trials a study of 64 trials' worth of runs runs (the study's
    sequence; a pruned trial counts its share)
