# imu_loss.yaml — the IMU falls silent in hover: the controller must disarm within its bound.
#
# Set-up. hover.yaml's take-off to (0, 0, -1) m; at t = 6 s the IMU node stops sending (a sensor
# dropout in the plant's IMU device: its ImuSample transfers never reach the bus) until the end.
#
# Expected (docs/controller.md, "Failsafes": IMU silence > fs.imu_timeout = 50 ms => disarm). With no
# IMU sample there is no control cycle, so the silence is seen by the controller's watchdog on the
# mocap poses: the first pose captured more than 50 ms after the last sample (5.998 s) disarms.
# Poses are captured every 10 ms, so the bound from the fault is 50 ms + one mocap period = 60 ms
# (measured: 50 ms). The State names the reason, imu_silence, with the action disarm.
#
# The motors. The watchdog's zero RawCommand answers no IMU sample; lockstep ignores such commands
# (the plant's rule that keeps a run deterministic), so the ESCs stop the motors on their own
# timeout, esc.timeout_s = 0.2 s after the last command: motors off within 0.25 s of the fault. On a
# real bus the ESCs would take the zero command at once. A vehicle without an IMU cannot fly: it
# falls from 1 m and touches down within about 0.7 s (0.2 s + the fall of 0.9 m, 0.43 s).
name: imu_loss
description: the IMU falls silent at t = 6 s in hover; imu_silence => disarm within 60 ms
duration_s: 9
seed: 81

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
    sensor: {device: imu, mode: dropout}

expect:
  - name: hovering before the fault
    metric: position_error
    window_s: [4, 6]
    max: 0.02
  - name: imu_silence engages within 60 ms of the fault
    metric: failsafe_delay
    reason: imu_silence
    action: disarm
    max: 0.060
  - name: disarmed within 60 ms of the fault
    metric: disarm_delay
    max: 0.060
  - name: the ESCs stop the motors within 0.25 s (their 0.2 s timeout)
    metric: motors_off_delay
    min: 0.19
    max: 0.25
  - name: the vehicle is down within 1 s
    metric: touchdown_delay
    max: 1.0
  - name: the plant's IMU sent nothing after the fault
    counter: plant.faults.entries.0.matched
    min: 1000
