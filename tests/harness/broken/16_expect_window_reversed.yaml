# error: expect[0].window_s: t1 must be after t0
name: x
duration_s: 5
expect:
  - metric: p_x_m
    window_s: [4, 2]
    max: 1
