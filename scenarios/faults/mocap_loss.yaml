# mocap_loss.yaml — the mocap bridge falls silent in hover: the controller must land, then disarm.
#
# Set-up. hover.yaml's take-off to (0, 0, -1) m; at t = 6 s the mocap device stops delivering poses
# (a sensor dropout) until the end.
#
# Expected (docs/controller.md, "Failsafes": newest mocap capture older than fs.mocap_timeout = 100 ms
# => land). The last pose delivered before the fault was captured 10 ms earlier (mocap latency), so
# the failsafe engages at most 100 ms + one IMU period (2 ms) after the fault (measured: 82 ms). The
# land mode then descends at land.speed (0.4 m/s) on the IMU alone (the estimator's dead
# reckoning) and touches the floor gently: the bound is 1 m/s (measured 0.42 m/s; a fall from 1 m
# would hit at 4.2 m/s), within 4 s (0.9 m at 0.4 m/s is 2.25 s, plus the slew; measured 2.79 s).
#
# Finding. On the IMU alone the vehicle does not come to rest on its feet: the impact corrupts the
# dead-reckoned velocity (about 0.1 m/s in x at touchdown, against 0.006 m/s true), the position
# loop tilts the vehicle on its feet to correct an error that is not there, and it hops; land
# detection (|v| < 0.1 m/s for 1 s) never fires. What disarms it is the land mode's backstop,
# land.timeout, set here to 4 s (default 60 s): disarmed 4 s after the failsafe engaged, 4.08 s
# after the fault. With mocap, the same landing settles and disarms by detection in 1.3 s
# (docs/faults.md).
name: mocap_loss
description: the mocap poses stop at t = 6 s in hover; mocap_silence => land, then disarm
duration_s: 14
seed: 82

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

controller:
  land: {timeout: 4.0}

faults:
  - at_s: 6.0
    sensor: {device: mocap, mode: dropout}

expect:
  - name: hovering before the fault
    metric: position_error
    window_s: [4, 6]
    max: 0.02
  - name: mocap_silence engages within 102 ms of the fault (100 ms + one IMU period)
    metric: failsafe_delay
    reason: mocap_silence
    action: land
    max: 0.102
  - name: a gentle touchdown (a landing, not a fall)
    metric: touchdown_speed
    max: 1.0
  - name: down within 4 s
    metric: touchdown_delay
    max: 4.0
  - name: level on the way down (no loss of control before the touchdown)
    metric: q_x
    stat: max_abs
    window_s: [6, 8.7]
    max: 0.01
  - name: disarmed by land.timeout, 4 s after the failsafe engaged
    metric: disarm_delay
    min: 4.0
    max: 4.1
  - name: no fly-away (within 0.5 m of the hover point in x)
    metric: p_x_m
    stat: max_abs
    window_s: [6, 14]
    max: 0.5
