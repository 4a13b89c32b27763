# takeoff.yaml — the board tier's short scenario where a bus is slow (the emulated CAN controllers
# run lockstep at a fraction of real time): hover.yaml cut to 5 s. Take off from the floor to
# (0, 0, -0.3) m (0.2 m at the hold mode's 0.5 m/s: under half a second) and hold it.
#
# Bounds: from t = 3 s the RMS distance from the reference stays under 1 cm and the vehicle never
# tilts more than about 3 degrees, as in hover.yaml.
name: takeoff
description: take off to (0, 0, -0.3) m and hold it for 2 s (the board tier on a slow bus)
duration_s: 5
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
    p_ref_W_m: [0.0, 0.0, -0.3]
    yaw_rad: 0.0

expect:
  - metric: position_error
    window_s: [3, 5]
    max: 0.01
  - name: no tilt (q_x)
    metric: q_x
    stat: max_abs
    window_s: [3, 5]
    max: 0.03
  - name: no tilt (q_y)
    metric: q_y
    stat: max_abs
    window_s: [3, 5]
    max: 0.03
