# A small sweep for the report tests: a 7 s hover, two bounds on its position error times two seeds.
# The tight bound (10 um) fails in both seeds, so the sweep has passing and failing runs; the sweep
# check (the position error is the same within a factor of 2 in every run) is judged only when every
# run is in.
sweep:
  name: small_hover
  base: ../../../scenarios/hover.yaml
  parameters:
    - key: expect[metric=position_error].max
      label: maxerr
      values: [0.01, 0.00001]
  seeds: [1, 2]
  set:
    duration_s: 7
    expect[metric=position_error].window_s: [5, 7]
    expect[name=never above 1.02 m].window_s: [5, 7]
    expect[name=never below 0.98 m].window_s: [5, 7]
    expect[metric=q_x].window_s: [5, 7]
    expect[metric=q_y].window_s: [5, 7]
  checks:
    - metric: position_error
      scales_as: {}
      tol: 1
