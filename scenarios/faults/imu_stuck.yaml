# imu_stuck.yaml — the IMU freezes in hover: it goes on sending, but every sample repeats the last
# good one. The controller must see it for what it is and disarm.
#
# Set-up. hover.yaml's take-off to (0, 0, -1) m; at t = 6 s the IMU device sticks (its readings
# frozen at the first sample of the fault) until the end. Its samples keep their rate and their
# timestamps, so no silence failsafe can fire.
#
# Expected (docs/controller.md, "Failsafes": every channel of the sample bit-identical to the
# previous one for fs.imu_stuck_time = 0.1 s => disarm). A real IMU's readings differ from sample to
# sample by their noise (the gyro's alone spans ~2000 float16 steps near hover), so a run of
# identical samples is a frozen sensor. The run starts with the fault's first sample at 6.000 s and
# reaches 0.1 s at the 6.100 s sample: the failsafe engages within 102 ms (one IMU period of margin),
# reason imu_stuck, action disarm; the disarmed controller commands zero, which the ESCs take at
# once (the command answers an IMU sample), and the vehicle falls from 1 m.
#
# Without the failsafe (the controller before it): the estimator integrated the frozen gyro and
# accelerometer, the vehicle tilted past 60 degrees 0.61 s after the fault and hit the floor at
# 3.6 m/s, upside down.
name: imu_stuck
description: the IMU freezes at t = 6 s in hover; imu_stuck => disarm within 102 ms
duration_s: 9
seed: 85

vehicle:
  extra_contact_points_B_m: [[0.15, 0.15, 0.10], [0.15, -0.15, 0.10], [-0.15, 0.15, 0.10], [-0.15, -0.15, 0.10]]

initial:
  p_WB_W_m: [0.0, 0.0, -0.1]

walls:
  - name: floor
    point_W_m: [0.0, 0.0, 0.0]
    normal_W: [0.0, 0.0, -1.0]

ground_station:
  - t_s: 0.5
    arm: true
    mode: hold
    p_ref_W_m: [0.0, 0.0, -1.0]
    yaw_rad: 0.0

faults:
  - at_s: 6.0
    sensor: {device: imu, mode: stuck}

expect:
  - name: hovering before the fault
    metric: position_error
    window_s: [4, 6]
    max: 0.02
  - name: imu_stuck engages within 102 ms of the fault
    metric: failsafe_delay
    reason: imu_stuck
    action: disarm
    max: 0.102
  - name: disarmed within 102 ms of the fault
    metric: disarm_delay
    max: 0.102
  - name: the motors stop within 0.12 s (the disarmed commands answer IMU samples)
    metric: motors_off_delay
    max: 0.12
  - name: the plant's IMU sent frozen samples (every one after the fault)
    counter: plant.faults.entries.0.matched
    min: 1000
