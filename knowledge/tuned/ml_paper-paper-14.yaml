# Parameters found by cogarch tune; apply them with --params FILE (run, compare, sweep).
agents:
  ml:
    eta: 0.10354856661407168
    eta_failure: 0.28331071081893744
    initial_weight: 0.35241011508818576
    abstract_threshold: 0.23145560258142345
    scarce: 0.37496302032344647
    bias_scale: 2.454499501274849
    difficulty_weight: 1.4046971845956495
tuned:
  agent: ml@paper
  scenario: paper-14
  mode: graded
  steps: 40000
  seeds:
  - 1001
  - 1002
  - 1003
  - 1004
  - 1005
  sampler_seed: 568987839
  trial: 54
  value: 0.111366
  objective: mean tail pain over the tuning seeds
  trials: 38
  pruned: 192
  runs: 64.62
  budget: 'trials'' worth of runs: a completed trial counts 1, a pruned one the share
    of its runs it ran'
