# error: expect[0].metric: failsafe_delay needs a reason
name: x
duration_s: 5
faults:
  - at_s: 1
    sensor: {device: imu, mode: dropout}
expect:
  - metric: failsafe_delay
    max: 1
