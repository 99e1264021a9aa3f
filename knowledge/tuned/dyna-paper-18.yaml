# Parameters found by cogarch tune; apply them with --params FILE (run, compare, sweep).
agents:
  dyna:
    bins: 2
    readings: all
    pain_bins: 3
    discount: 0.90930252676826
    explore_fraction: 0.8017412175947252
    initial_q: null
    planning_steps: 3
tuned:
  agent: dyna
  scenario: paper-18
  mode: graded
  steps: 50000
  seeds:
  - 1001
  - 1002
  - 1003
  - 1004
  - 1005
  sampler_seed: 1582677485
  trial: 337
  value: 0.821793
  objective: mean tail pain over the tuning seeds
  trials: 26
  pruned: 315
  runs: 64.92
  budget: 'trials'' worth of runs: a completed trial counts 1, a pruned one the share
    of its runs it ran'
