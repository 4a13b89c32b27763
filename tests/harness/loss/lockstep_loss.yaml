# lockstep_loss.yaml — hover with one IMU sample and one RawCommand lost on the way, as a real bus
# loses frames (action `lose`: the plant's loop is not told). tests/harness/lockstep_loss.sh runs it.
#
# Expected: hil-plant's reply timeout (0.25 s by default with a `lose` fault) runs out twice and it
# retransmits the outstanding sample each time; hil-controller runs the cycle of the sample it never
# got, and answers the duplicate of the sample whose answer was lost with that same answer. The
# vehicle flies exactly as without the losses (the same truth.csv), every expectation passes, and the
# run fails its "record complete" check, naming the two resends.
name: lockstep_loss
description: hover; one ImuSample (2.998 s) and one RawCommand (answering 4.998 s) lost; recovered, record incomplete
duration_s: 8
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
    window_s: [5, 8]
    max: 0.01
  - name: never above 1.02 m
    metric: p_z_m
    stat: min
    window_s: [5, 8]
    min: -1.02
  - name: never below 0.98 m
    metric: p_z_m
    stat: max
    window_s: [5, 8]
    max: -0.98
  - name: no tilt (q_x)
    metric: q_x
    stat: max_abs
    window_s: [5, 8]
    max: 0.03
  - name: no tilt (q_y)
    metric: q_y
    stat: max_abs
    window_s: [5, 8]
    max: 0.03

# The 50th matching transfer of each window: the sample of 2.998 s, the answer to the sample of
# 4.998 s. The retransmission is the 51st: it gets through.
faults:
  - at_s: 2.9
    until_s: 3.0
    frames: {message: imu, action: lose, every: 50}
  - at_s: 4.9
    until_s: 5.0
    frames: {message: raw_command, direction: rx, action: lose, every: 50}
