# error: 49_step_not_dividing_plant_periods.yaml:5:3: physics.dt_us: hil-plant would refuse the run: --telemetry-every-us: 4000 is not a multiple of physics.dt_us (5000)
name: x
duration_s: 5
physics:
  dt_us: 5000
imu:
  rate_hz: 200
