# Parameters found by cogarch tune; apply them with --params FILE (run, compare, sweep).
agents:
  ml:
    abstract_threshold: 0.5249969017997874
    bias_scale: 8.365548645875965
    difficulty_weight: 2.985103095049246
    eta: 0.025603116814174376
    eta_failure: 0.39929218191766597
    initial_weight: 0.7391490543695491
    scarce: 0.7098970742218613
tuned:
  agent: ml@extended
  scenario: paper-14
  mode: graded
  steps: 40000
  seeds:
  - 1001
  - 1002
  - 1003
  - 1004
  - 1005
  sampler_seed: 1029648169
  trial: 17
  value: 0.043153
  objective: mean tail pain over the tuning seeds
  trials: 61
  pruned: 31
  runs: 64
  chosen: best of the trials a study of 64 trials' worth of runs runs (the study's
    sequence; a pruned trial counts its share)
