# Parameters found by cogarch tune; apply them with --params FILE (run, compare, sweep).
agents:
  falcon:
    discount: 0.8709375527045855
    explore_fraction: 0.8386411898998196
    initial_q: 0.8651924713572765
    td_alpha: 0.6410592109099412
    vigilance:
    - 0.0470733140696003
    - 0.2
    - 0.5
tuned:
  agent: falcon
  scenario: paper-6
  mode: graded
  steps: 20000
  seeds:
  - 1001
  - 1002
  - 1003
  - 1004
  - 1005
  sampler_seed: 1836068983
  trial: 178
  value: 0.584746
  objective: mean tail pain over the tuning seeds
  trials: 29
  pruned: 191
  runs: 64.0
  budget: 'trials'' worth of runs: a completed trial counts 1, a pruned one the share
    of its runs it ran'
