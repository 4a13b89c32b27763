# error: 'tol' belongs with 'near'
name: x
duration_s: 5
expect:
  - metric: p_x_m
    max: 1
    tol: 0.1
