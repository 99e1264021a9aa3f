# Parameters found by cogarch tune; apply them with --params FILE (run, compare, sweep).
agents:
  q:
    bins: 2
    readings: availability
    pain_bins: 3
    alpha: 0.5920980169166992
    discount: 0.5662521314926623
    explore_fraction: 0.07084789915200308
    initial_q: null
tuned:
  agent: q
  mode: graded
  seeds:
  - 1001
  - 1002
  - 1003
  - 1004
  - 1005
  from: paper-6 trial 705 (its study's value 0.052910)
  objective: geometric mean over sizes of the mean tail pain over the tuning seeds
  levels:
  - 6
  - 10
  - 14
  - 18
  tails:
    paper-6: 0.05291
    paper-10: 0.260747
    paper-14: 0.66974
    paper-18: 0.863283
  value: 0.29885
  candidates:
  - paper-6 trial 677
  - paper-6 trial 593
  - paper-6 trial 705
  - paper-10 trial 492
  - paper-10 trial 480
  - paper-10 trial 490
