# Parameters found by cogarch tune; apply them with --params FILE (run, compare, sweep).
agents:
  oracle:
    scarce: 0.7
tuned:
  agent: oracle
  scenario: paper-6
  mode: graded
  steps: 20000
  seeds:
  - 1001
  - 1002
  - 1003
  - 1004
  - 1005
  sampler_seed: 1025909011
  trial: 5
  value: 0.041137
  objective: mean tail pain over the tuning seeds
  trials: 6
  pruned: 1
  budget: completed trials; pruned trials are not counted
