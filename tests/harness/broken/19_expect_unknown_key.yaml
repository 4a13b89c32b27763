# error: expect[0].maximum: unknown key
name: x
duration_s: 5
expect:
  - metric: p_x_m
    maximum: 1
