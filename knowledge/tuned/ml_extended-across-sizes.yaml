# Parameters found by cogarch tune; apply them with --params FILE (run, compare, sweep).
agents:
  ml:
    eta: 0.08669240885479819
    eta_failure: 0.08365797431824026
    initial_weight: 0.7620122916878188
    abstract_threshold: 0.483766821341757
    scarce: 0.6574106559092209
    bias_scale: 18.73855263939612
    difficulty_weight: 1.8531293257661494
tuned:
  agent: ml@extended
  mode: graded
  seeds:
  - 1001
  - 1002
  - 1003
  - 1004
  - 1005
  from: paper-10 trial 34 (its study's value 0.042998)
  objective: geometric mean over sizes of the mean tail pain over the tuning seeds
  levels:
  - 6
  - 10
  - 14
  - 18
  tails:
    paper-6: 0.041169
    paper-10: 0.042998
    paper-14: 0.043153
    paper-18: 0.043156
  value: 0.042611
  candidates:
  - paper-6 trial 1
  - paper-6 trial 4
  - paper-6 trial 7
  - paper-10 trial 34
  - paper-10 trial 55
  - paper-10 trial 70
  - paper-14 trial 17
  - paper-14 trial 2
  - paper-14 trial 6
  - paper-18 trial 9
  - paper-18 trial 11
  - paper-18 trial 13
