# Parameters found by cogarch tune; apply them with --params FILE (run, compare, sweep).
agents:
  dyna:
    bins: 2
    readings: all
    pain_bins: 2
    discount: 0.7617540384127202
    explore_fraction: 0.22489878311504186
    initial_q: null
    planning_steps: 26
tuned:
  agent: dyna
  scenario: paper-10
  mode: graded
  steps: 30000
  seeds:
  - 1001
  - 1002
  - 1003
  - 1004
  - 1005
  sampler_seed: 1351497183
  trial: 319
  value: 0.240329
  objective: mean tail pain over the tuning seeds
  trials: 128
  pruned: 646
  budget: completed trials; pruned trials are not counted
