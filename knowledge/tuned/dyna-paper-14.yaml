# Parameters found by cogarch tune; apply them with --params FILE (run, compare, sweep).
agents:
  dyna:
    bins: 2
    discount: 0.5906400409006212
    explore_fraction: 0.05375618726591952
    initial_q: null
    pain_bins: 4
    planning_steps: 20
    readings: all
tuned:
  agent: dyna
  scenario: paper-14
  mode: graded
  steps: 40000
  seeds:
  - 1001
  - 1002
  - 1003
  - 1004
  - 1005
  sampler_seed: 1474556358
  trial: 31
  value: 0.65176
  objective: mean tail pain over the tuning seeds
  trials: 26
  pruned: 306
  runs: 64.0
  budget: 'trials'' worth of runs: a completed trial counts 1, a pruned one the share
    of its runs it ran'
