# Parameters found by cogarch tune; apply them with --params FILE (run, compare, sweep).
agents:
  oracle:
    scarce: 0.7
tuned:
  agent: oracle
  scenario: paper-10
  mode: graded
  steps: 30000
  seeds:
  - 1001
  - 1002
  - 1003
  - 1004
  - 1005
  sampler_seed: 1058614809
  trial: 3
  value: 0.043041
  objective: mean tail pain over the tuning seeds
  trials: 5
  pruned: 2
  budget: completed trials; pruned trials are not counted
