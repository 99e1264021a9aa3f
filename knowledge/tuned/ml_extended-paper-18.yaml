# Parameters found by cogarch tune; apply them with --params FILE (run, compare, sweep).
agents:
  ml:
    abstract_threshold: 0.6540846582355022
    bias_scale: 2.8735437282405836
    difficulty_weight: 0.7501818568177796
    eta: 0.041075608495664946
    eta_failure: 0.013252912958486232
    initial_weight: 0.8433959456205877
    scarce: 0.7092332999106912
tuned:
  agent: ml@extended
  scenario: paper-18
  mode: graded
  steps: 50000
  seeds:
  - 1001
  - 1002
  - 1003
  - 1004
  - 1005
  sampler_seed: 887710466
  trial: 9
  value: 0.043178
  objective: mean tail pain over the tuning seeds
  trials: 62
  pruned: 26
  runs: 64
  chosen: best of the trials a study of 64 trials' worth of runs runs (the study's
    sequence; a pruned trial counts its share)
