# Parameters found by cogarch tune; apply them with --params FILE (run, compare, sweep).
agents:
  q:
    bins: 2
    readings: all
    pain_bins: null
    alpha: 0.7610008177573955
    discount: 0.7824902171495484
    explore_fraction: 0.7817483344729131
    initial_q: null
tuned:
  agent: q
  scenario: paper-6
  mode: graded
  steps: 20000
  seeds:
  - 1001
  - 1002
  - 1003
  - 1004
  - 1005
  sampler_seed: 1245944247
  trial: 310
  value: 0.171373
  objective: mean tail pain over the tuning seeds
  trials: 56
  pruned: 583
  runs: 128.62
  budget: 'trials'' worth of runs: a completed trial counts 1, a pruned one the share
    of its runs it ran'
