# error: 7:13: expect[0].metric: no built-in metric or signal 'contact_forse' in this run; did you mean 'contact_force'?
name: x
duration_s: 5
walls:
  - {point_W_m: [1, 0, 0], normal_W: [-1, 0, 0], ft_sensor: {rate_hz: 500}}
expect:
  - metric: contact_forse
    max: 1
