# error: a relative tolerance needs near != 0
name: x
duration_s: 5
expect:
  - metric: p_x_m
    near: 0
    tol: 0.1
    relative: true
