# Parameters found by cogarch tune; apply them with --params FILE (run, compare, sweep).
agents:
  oracle:
    scarce: 0.7
tuned:
  agent: oracle
  scenario: paper-14
  mode: graded
  steps: 40000
  seeds:
  - 1001
  - 1002
  - 1003
  - 1004
  - 1005
  sampler_seed: 947186176
  trial: 5
  value: 0.043159
  objective: mean tail pain over the tuning seeds
  trials: 4
  pruned: 3
  budget: completed trials; pruned trials are not counted
