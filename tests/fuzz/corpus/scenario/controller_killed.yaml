# controller_killed.yaml — hil-controller is killed (SIGKILL) in hover: the ESCs must stop the
# motors after their timeout, the harness must say which process died and when, and the bus log
# must be complete and readable.
#
# Set-up. hover.yaml's take-off to (0, 0, -1) m; at t = 6 s (bus time) the harness sends SIGKILL to
# hil-controller. harness.expect_end says the run is to end with "controller died"; the harness
# then tells hil-plant (SIGUSR1) to stop waiting for replies and run on to the end, so what the
# emulated ESCs do without a controller is recorded.
#
# Expected. The ESCs stop their motors when no valid command came for esc.timeout_s = 0.2 s
# (docs/plant.md); the vehicle
# falls 0.9 m and hits the floor about 0.65 s after the kill. The outcome names the process and the
# time ("hil-controller died (killed by SIGKILL) at t=6.0xx s"). The signal goes out when the
# recorded bus time has reached 6 s; the harness polls every 0.5 ms of wall time while a process
# fault is pending and lockstep runs about 60x real time, so it lands up to some tens of ms of
# simulated time late (measured: docs/faults.md): controller_died_at within [6.0, 6.1] s. Motors-off
# and touchdown are measured from that death (lockstep cannot pass an unanswered sample, so it is
# within a sample of the controller's last reply): motors off 0.2 s later, within [0.19, 0.21] s.
# Every RawCommand the plant received is in bus.log and every line of it parses.
name: controller_killed
description: SIGKILL to hil-controller at t = 6 s in hover; ESC timeout stops the motors; the run says who died when
duration_s: 9
seed: 88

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

harness:
  expect_end: controller_died

faults:
  - at_s: 6.0
    process: controller
    signal: KILL

expect:
  - name: hovering before the fault
    metric: position_error
    window_s: [4, 6]
    max: 0.02
  - name: the harness saw the controller die at the kill
    metric: controller_died_at
    min: 6.0
    max: 6.1
  - name: the ESCs stop the motors after their 0.2 s timeout
    metric: motors_off_delay
    min: 0.19
    max: 0.21
  - name: the vehicle is down within 1 s
    metric: touchdown_delay
    max: 1.0
  - name: the plant ran on without a controller
    counter: plant.samples_after_controller_gone
    min: 1
  - name: every RawCommand the plant received is in bus.log
    counter: bus.messages.uavcan.equipment.esc.RawCommand
    equals: plant.raw_commands.received
  - name: every line of bus.log parses
    counter: bus.bad_lines
    equals: 0
