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
  mode: graded
  seeds:
  - 1001
  - 1002
  - 1003
  - 1004
  - 1005
  from: paper-10 trial 319 (its study's value 0.240329)
  objective: geometric mean over sizes of the mean tail pain over the tuning seeds
  levels:
  - 6
  - 10
  - 14
  - 18
  tails:
    paper-6: 0.096243
    paper-10: 0.240329
    paper-14: 0.683602
    paper-18: 0.793239
  value: 0.334654
  candidates:
  - paper-6 trial 1070
  - paper-6 trial 216
  - paper-6 trial 1822
  - paper-10 trial 319
  - paper-10 trial 344
  - paper-10 trial 750
