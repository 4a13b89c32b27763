# error: expect[0].window_s[1]: must be in [0, 5]
name: x
duration_s: 5
expect:
  - metric: p_x_m
    window_s: [1, 9]
    max: 1
