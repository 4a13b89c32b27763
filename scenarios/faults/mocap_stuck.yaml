# mocap_stuck.yaml — the mocap bridge freezes in hover: it goes on sending poses with fresh capture
# times, but every pose repeats the last good one. The controller must stop trusting them and land.
#
# Set-up. hover.yaml's take-off to (0, 0, -1) m; at t = 6 s the mocap device sticks (its poses frozen
# at the first pose of the fault) until the end.
#
# Expected (docs/controller.md, "Failsafes": every pose bit-identical to the previous one for
# fs.mocap_stuck_time = 0.1 s of capture time => land; the frozen poses are then neither fused nor
# fresh, so mocap_silence follows). A real mocap's poses differ by their noise (~10 counts of the
# quaternion's int15, ~5000 float32 steps of position), so a run of identical poses is a frozen
# bridge. The run starts with the pose captured at 6.000 s and reaches 0.1 s with the one captured at
# 6.100 s, delivered 10 ms later: the failsafe engages within 112 ms (one IMU period of margin). The
# land mode then descends on the IMU alone, as for a silent mocap (mocap_loss.yaml): a gentle
# touchdown, and land.timeout (4 s here) disarms.
#
# Without the failsafe: the estimator kept fusing the frozen pose, the position loop held the
# vehicle to a place it no longer was: 0.14 m RMS off station over the 3 s after the fault.
name: mocap_stuck
description: the mocap poses freeze at t = 6 s in hover; mocap_stuck => land, then disarm
duration_s: 14
seed: 86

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
    sensor: {device: mocap, mode: stuck}

expect:
  - name: hovering before the fault
    metric: position_error
    window_s: [4, 6]
    max: 0.02
  - name: mocap_stuck engages within 112 ms of the fault
    metric: failsafe_delay
    reason: mocap_stuck
    action: land
    max: 0.112
  - name: a gentle touchdown (a landing, not a fall)
    metric: touchdown_speed
    max: 1.0
  - name: down within 4 s
    metric: touchdown_delay
    max: 4.0
  - name: disarmed by land.timeout, 4 s after the failsafe engaged
    metric: disarm_delay
    min: 4.0
    max: 4.2
  - name: no fly-away (within 0.5 m of the hover point in x)
    metric: p_x_m
    stat: max_abs
    window_s: [6, 14]
    max: 0.5
  - name: the frozen poses were refused
    counter: controller.controller.mocap_stuck
    min: 10
