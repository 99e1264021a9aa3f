# Parameters found by cogarch tune; apply them with --params FILE (run, compare, sweep).
agents:
  ml:
    abstract_threshold: 0.8218995085327385
    bias_scale: 1.512261420788673
    difficulty_weight: 3.9422770260246347
    eta: 0.04233119015613831
    eta_failure: 0.20647571817510185
    initial_weight: 0.8299058600942618
    scarce: 0.698210866147142
tuned:
  agent: ml@extended
  scenario: paper-6
  mode: graded
  steps: 20000
  seeds:
  - 1001
  - 1002
  - 1003
  - 1004
  - 1005
  sampler_seed: 380902356
  trial: 1
  value: 0.041169
  objective: mean tail pain over the tuning seeds
  trials: 62
  pruned: 23
  runs: 64
  chosen: best of the trials a study of 64 trials' worth of runs runs (the study's
    sequence; a pruned trial counts its share)
