# error: 6:13: expect[0].metric: no built-in metric or signal 'wall1_fn_N' in this run; did you mean 'wall0_fn_N'?
name: x
duration_s: 5
walls: [{point_W_m: [1, 0, 0], normal_W: [-1, 0, 0]}]
expect:
  - metric: wall1_fn_N
    stat: max
    max: 1
