# bad_frames.yaml — corrupted, repeated, reordered and foreign frames in hover: every one is rejected
# and counted by reason in the process that receives it, none is acted on, and the counters equal
# what the plant's fault injector says it did.
#
# Set-up. hover.yaml's take-off to (0, 0, -1) m; from t = 4 s to 10 s the plant's bus adapter damages
# its own transfers (tx, received by the controller) and the controller's (rx, received by the
# plant), and a node with ID 41 (not the ground station, 40) sends "disarm, land" at 10 Hz.
#
# Each corrupted transfer has its LAST frame damaged, so it makes exactly one rejection where it is
# received (docs/faults.md): a bit flip in the data of a multi-frame transfer is a
# CRC mismatch (CRC-16-CCITT detects every 1..3-bit error), a flipped toggle bit a wrong toggle, a
# frame one byte short (DLC - 1) a CRC mismatch; a repeated n-frame transfer is one duplicate and
# n - 1 missed starts; two swapped poses make the older one out of order. The injector counts
# what it did and predicts these counts (reports.hil-plant.faults.expected_*); the expectations
# require the controller's and the plant's receive counters, and the recorder's decode of bus.log,
# to equal them exactly, and the vehicle to stay armed in hold, on station.
name: bad_frames
description: corrupted, repeated, reordered and foreign frames in hover; all rejected, counted, never acted on
duration_s: 12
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
  - at_s: 4.0
    until_s: 10.0
    frames: {message: mocap, action: corrupt, mode: bit_flip, bits: 3, every: 7}
  - at_s: 4.0
    until_s: 10.0
    frames: {message: imu, action: corrupt, mode: tail, every: 50}
  - at_s: 4.0
    until_s: 10.0
    frames: {message: esc_status, action: corrupt, mode: dlc, every: 5}
  - at_s: 4.0
    until_s: 10.0
    frames: {message: mocap, action: duplicate, every: 11}
  - at_s: 4.0
    until_s: 10.0
    frames: {message: mocap, action: reorder, every: 13}
  - at_s: 4.0
    until_s: 10.0
    frames: {message: raw_command, direction: rx, action: corrupt, mode: tail, every: 100}
  - at_s: 4.0
    until_s: 10.0
    frames: {message: raw_command, direction: rx, action: duplicate, probability: 0.02}
  - at_s: 4.0
    until_s: 10.0
    foreign_command: {node: 41, rate_hz: 10, arm: false, mode: land}

expect:
  - name: faults were injected (CRC-damaged transfers)
    counter: plant.faults.expected_rejections.vehicle.crc_mismatch
    min: 100
  - name: "controller: CRC mismatches = injected"
    counter: controller.dronecan_rx.crc_mismatch
    equals: plant.faults.expected_rejections.vehicle.crc_mismatch
  - name: "controller: wrong toggles = injected"
    counter: controller.dronecan_rx.wrong_toggle
    equals: plant.faults.expected_rejections.vehicle.wrong_toggle
  - name: "controller: duplicates = injected"
    counter: controller.dronecan_rx.duplicate
    equals: plant.faults.expected_rejections.vehicle.duplicate
  - name: "controller: missed starts = injected"
    counter: controller.dronecan_rx.missed_start
    equals: plant.faults.expected_rejections.vehicle.missed_start
  - name: "controller: out-of-order poses = injected"
    counter: controller.controller.mocap_out_of_order
    equals: plant.faults.expected_controller.mocap_out_of_order
  - name: "controller: commands from node 41 rejected = sent"
    counter: controller.controller.cmd_foreign_source
    equals: plant.faults.expected_controller.cmd_foreign_source
  - name: "plant: wrong toggles = injected"
    counter: plant.buses.vehicle.dronecan_rx.wrong_toggle
    equals: plant.faults.expected_rejections.plant.wrong_toggle
  - name: "plant: duplicates = injected"
    counter: plant.buses.vehicle.dronecan_rx.duplicate
    equals: plant.faults.expected_rejections.plant.duplicate
  - name: "recorder (hil decode of bus.log): CRC mismatches = injected"
    counter: "bus.rejected.vehicle: CRC mismatch"
    equals: plant.faults.expected_rejections.vehicle.crc_mismatch
  - name: never acted on - armed throughout
    metric: ctl_armed
    stat: min
    window_s: [2, 12]
    min: 1
  - name: never acted on - hold mode throughout
    metric: ctl_mode
    stat: max
    window_s: [2, 12]
    max: 1
  - name: on station through the faults
    metric: position_error
    window_s: [4, 12]
    max: 0.02
