# Parameters found by cogarch tune; apply them with --params FILE (run, compare, sweep).
agents:
  q:
    bins: 5
    readings: pains
    pain_bins: 4
    alpha: 0.05555687839937821
    discount: 0.9573606212070013
    explore_fraction: 0.2618855432097627
    initial_q: null
tuned:
  agent: q
  scenario: paper-10
  mode: graded
  steps: 30000
  seeds:
  - 1001
  - 1002
  - 1003
  - 1004
  - 1005
  sampler_seed: 1859464272
  trial: 76
  value: 0.618033
  objective: mean tail pain over the tuning seeds
  trials: 82
  pruned: 369
  runs: 128.76
  budget: 'trials'' worth of runs: a completed trial counts 1, a pruned one the share
    of its runs it ran'
