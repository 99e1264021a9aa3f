# Parameters found by cogarch tune; apply them with --params FILE (run, compare, sweep).
agents:
  ml:
    eta: 0.29478812403951815
    eta_failure: 0.451991574197486
    initial_weight: 0.8479899377412686
    abstract_threshold: 0.059353467862889864
    scarce: 0.5161075886913338
    bias_scale: 12.233660993661653
    difficulty_weight: 1.266104825976373
tuned:
  agent: ml@paper
  scenario: paper-10
  mode: graded
  steps: 30000
  seeds:
  - 1001
  - 1002
  - 1003
  - 1004
  - 1005
  sampler_seed: 646436006
  trial: 9
  value: 0.11
  objective: mean tail pain over the tuning seeds
  trials: 50
  pruned: 87
  runs: 64.0
  budget: 'trials'' worth of runs: a completed trial counts 1, a pruned one the share
    of its runs it ran'
