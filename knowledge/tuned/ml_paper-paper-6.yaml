# Parameters found by cogarch tune; apply them with --params FILE (run, compare, sweep).
agents:
  ml:
    eta: 0.7724795769196474
    eta_failure: 0.12141485061277105
    initial_weight: 0.7431009997516819
    abstract_threshold: 0.24987233536059927
    scarce: 0.43628937230322234
    bias_scale: 2.1549342392856285
    difficulty_weight: 1.2206169709867623
tuned:
  agent: ml@paper
  scenario: paper-6
  mode: graded
  steps: 20000
  seeds:
  - 1001
  - 1002
  - 1003
  - 1004
  - 1005
  sampler_seed: 1340796805
  trial: 57
  value: 0.108504
  objective: mean tail pain over the tuning seeds
  trials: 49
  pruned: 107
  runs: 64.46
  budget: 'trials'' worth of runs: a completed trial counts 1, a pruned one the share
    of its runs it ran'
