# Parameters found by cogarch tune; apply them with --params FILE (run, compare, sweep).
agents:
  q:
    bins: 4
    readings: pains
    pain_bins: 2
    alpha: 0.14234451954229982
    discount: 0.9650037524518806
    explore_fraction: 0.11759220600938847
    initial_q: 0.0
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
  trial: 144
  value: 0.802197
  objective: mean tail pain over the tuning seeds
  trials: 64
  pruned: 95
  budget: completed trials; pruned trials are not counted
