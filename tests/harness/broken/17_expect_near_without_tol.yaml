# error: 'near' needs 'tol'
name: x
duration_s: 5
expect:
  - metric: p_x_m
    near: 1
