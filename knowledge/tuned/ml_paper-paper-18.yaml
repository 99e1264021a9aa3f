# Parameters found by cogarch tune; apply them with --params FILE (run, compare, sweep).
agents:
  ml:
    eta: 0.041663766343219444
    eta_failure: 0.011855841915956044
    initial_weight: 0.46061886554554543
    abstract_threshold: 0.3925731498569525
    scarce: 0.35138011494352317
    bias_scale: 19.807396401227077
    difficulty_weight: 0.4448497023316182
tuned:
  agent: ml@paper
  scenario: paper-18
  mode: graded
  steps: 50000
  seeds:
  - 1001
  - 1002
  - 1003
  - 1004
  - 1005
  sampler_seed: 677141652
  trial: 170
  value: 0.111521
  objective: mean tail pain over the tuning seeds
  trials: 46
  pruned: 143
  runs: 64.2
  budget: 'trials'' worth of runs: a completed trial counts 1, a pruned one the share
    of its runs it ran'
