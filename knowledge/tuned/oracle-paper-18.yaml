# Parameters found by cogarch tune; apply them with --params FILE (run, compare, sweep).
agents:
  oracle:
    scarce: 0.7
tuned:
  agent: oracle
  scenario: paper-18
  mode: graded
  steps: 50000
  seeds:
  - 1001
  - 1002
  - 1003
  - 1004
  - 1005
  sampler_seed: 834840107
  trial: 5
  value: 0.043225
  objective: mean tail pain over the tuning seeds
  trials: 7
  pruned: 0
  budget: completed trials; pruned trials are not counted
