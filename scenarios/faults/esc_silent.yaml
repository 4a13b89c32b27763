# esc_silent.yaml — one ESC stops reporting (its node falls silent) in hover: the controller must
# detect it and land.
#
# Set-up. hover.yaml's take-off to (0, 0, -1) m; at t = 6 s ESC 2 (node 22) sends nothing more: no
# esc.Status, no NodeStatus. It still drives its motor (a dead transmitter, not a dead motor).
#
# Expected (docs/controller.md, "Failsafes": an ESC's Status silent > fs.esc_timeout = 250 ms =>
# land). Status comes at 20 Hz, so the last one before the fault is at most 50 ms old and the
# failsafe engages at most 250 ms + one IMU period (2 ms) after the fault (measured: 200 ms: the
# last Status went out at 5.95 s, ahead of that boundary's IMU sample, so it is stamped 5.948 s). The result names the reason, esc_offline. The landing is the
# normal one (mocap present): a gentle touchdown and a disarm by land detection (|v| < 0.1 m/s for
# 1 s) within 5 s of the fault. The ESC's missing NodeStatus (node_status_missing after 3 s) asks
# only for hold, below land: it changes nothing.
name: esc_silent
description: ESC 2 falls silent at t = 6 s in hover; esc_offline => land within 252 ms
duration_s: 13
seed: 83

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
    esc: {index: 2, mode: silent}

expect:
  - name: hovering before the fault
    metric: position_error
    window_s: [4, 6]
    max: 0.02
  - name: esc_offline engages within 252 ms of the fault (250 ms + one IMU period)
    metric: failsafe_delay
    reason: esc_offline
    action: land
    max: 0.252
  - name: not before the bound (the last Status was 50 ms before the fault)
    metric: failsafe_delay
    reason: esc_offline
    min: 0.15
  - name: a gentle touchdown
    metric: touchdown_speed
    max: 1.0
  - name: landed and disarmed by land detection within 5 s
    metric: disarm_delay
    max: 5.0
  - name: the silent ESC sent nothing after the fault (4 x 120 Status before it, 3 x 140 after)
    counter: plant.buses.vehicle.tx_transfers.uavcan.equipment.esc.Status
    equals: 900
  - name: every Status the plant sent is in the bus log
    counter: bus.messages.uavcan.equipment.esc.Status
    equals: plant.buses.vehicle.tx_transfers.uavcan.equipment.esc.Status
