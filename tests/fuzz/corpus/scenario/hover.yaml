# hover.yaml — take off from the floor and hold a hover point: the reference for noise and drift.
#
# The vehicle starts disarmed, resting on its four feet on the floor (a horizontal wall at z = 0,
# normal up: world NED, so "up" is -z). At t = 0.5 s the ground station arms it and commands hold at
# p_ref = (0, 0, -1) m; the controller's hold mode slews its setpoint there at hold.max_speed
# (0.5 m/s), so the climb takes about 2 s. From then on the vehicle hovers with the default sensor
# noise (IMU ADIS16448-class, mocap 0.3 mm / 0.1 deg at 100 Hz with 10 ms latency).
#
# Bounds: after settling (t >= 5 s) the RMS distance from the reference stays under 1 cm — the
# controller's own closed-loop test holds hover within 1 cm on an ideal model, and here the mocap
# noise (0.3 mm) and the estimator add only millimetres; the altitude stays within 2 cm of 1 m at
# every sample; the vehicle never tilts more than about 3 degrees (|q_x|, |q_y| < 0.03) without a push.
name: hover
description: take off to (0, 0, -1) m and hold it for 10 s with the default sensor noise
duration_s: 15
seed: 1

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

expect:
  - metric: position_error
    window_s: [5, 15]
    max: 0.01
  - name: never above 1.02 m
    metric: p_z_m
    stat: min
    window_s: [5, 15]
    min: -1.02
  - name: never below 0.98 m
    metric: p_z_m
    stat: max
    window_s: [5, 15]
    max: -0.98
  - name: no tilt (q_x)
    metric: q_x
    stat: max_abs
    window_s: [5, 15]
    max: 0.03
  - name: no tilt (q_y)
    metric: q_y
    stat: max_abs
    window_s: [5, 15]
    max: 0.03
