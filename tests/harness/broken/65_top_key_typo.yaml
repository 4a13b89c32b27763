# error: 3:1: expct: unknown key (did you mean 'expect'?)
name: x
expct:
  - metric: p_x_m
    max: 1
duration_s: 5
