# error: 5:13: expect[0].metric: no built-in metric or signal 'ctl_fext_x' in this run; did you mean 'ctl_fext_x_N'?
name: x
duration_s: 5
expect:
  - metric: ctl_fext_x
    max: 1
