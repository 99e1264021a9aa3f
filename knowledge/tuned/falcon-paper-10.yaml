# Parameters found by cogarch tune; apply them with --params FILE (run, compare, sweep).
agents:
  falcon:
    discount: 0.5605588923800946
    explore_fraction: 0.8632310532557987
    initial_q: 0.040328771185042606
    td_alpha: 0.37779589178191125
    vigilance:
    - 0.06475932727180483
    - 0.2
    - 0.5
tuned:
  agent: falcon
  scenario: paper-10
  mode: graded
  steps: 30000
  seeds:
  - 1001
  - 1002
  - 1003
  - 1004
  - 1005
  sampler_seed: 1972821321
  trial: 32
  value: 0.735082
  objective: mean tail pain over the tuning seeds
  trials: 27
  pruned: 295
  runs: 64.08
  budget: 'trials'' worth of runs: a completed trial counts 1, a pruned one the share
    of its runs it ran'
