# Parameters found by cogarch tune; apply them with --params FILE (run, compare, sweep).
agents:
  q:
    alpha: 0.13227447430228823
    bins: 3
    discount: 0.9787273123971468
    explore_fraction: 0.1644681358988922
    initial_q: 0.0
    pain_bins: 2
    readings: pains
tuned:
  agent: q
  scenario: paper-18
  mode: graded
  steps: 50000
  seeds:
  - 1001
  - 1002
  - 1003
  - 1004
  - 1005
  sampler_seed: 1611572322
  trial: 104
  value: 0.805818
  objective: mean tail pain over the tuning seeds
  trials: 55
  pruned: 80
  runs: 64.46
  budget: 'trials'' worth of runs: a completed trial counts 1, a pruned one the share
    of its runs it ran'
