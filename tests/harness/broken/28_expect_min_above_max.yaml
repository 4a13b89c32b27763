# error: min is above max
name: x
duration_s: 5
expect:
  - metric: p_x_m
    min: 2
    max: 1
