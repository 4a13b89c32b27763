# error: an expectation needs a bound
name: x
duration_s: 5
expect:
  - metric: p_x_m
