# error: 12:24: harness.telemetry_period_us: must be a multiple of the physics step (1000 us)
name: x
duration_s: 5
walls:
  - point_W_m: [0, 0, 0]
    normal_W: [0, 0, -1]
expect:
  - metric: position_error
    max: 1
harness:
  stall_timeout_s: 5
  telemetry_period_us: 1500
