# Parameters found by cogarch tune; apply them with --params FILE (run, compare, sweep).
agents:
  dyna:
    bins: 2
    readings: all
    pain_bins: 3
    discount: 0.8609994940247925
    explore_fraction: 0.12014977490917098
    initial_q: null
    planning_steps: 19
tuned:
  agent: dyna
  scenario: paper-6
  mode: graded
  steps: 20000
  seeds:
  - 1001
  - 1002
  - 1003
  - 1004
  - 1005
  sampler_seed: 441059013
  trial: 216
  value: 0.05156
  objective: mean tail pain over the tuning seeds
  trials: 55
  pruned: 453
  runs: 128.06
  budget: 'trials'' worth of runs: a completed trial counts 1, a pruned one the share
    of its runs it ran'
