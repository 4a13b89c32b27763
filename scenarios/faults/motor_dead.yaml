# motor_dead.yaml — one motor dies in hover: a quadrotor cannot fly on three rotors, and the run
# must say so (loss of control), run to its end and never hang.
#
# Set-up. hover.yaml's take-off to (0, 0, -1) m; at t = 6 s motor 0 (the front rotor, ESC 20) stops
# turning whatever it is commanded (thrust scale 0). Its ESC still answers and reports rpm 0.
#
# Expected. The controller has no failsafe for a lost rotor (docs/faults.md: none of
# its reasons fires: the IMU, mocap and every ESC keep talking), so it fights on: the mixer
# saturates (mixer_saturated counts it) and the vehicle rolls over and falls. The harness reports
# the loss of control (tilt above 60 degrees, or a floor impact above 2 m/s) within 1 s of the
# fault, the plant's physics stays finite through the crash, and the run completes.
name: motor_dead
description: motor 0 dies at t = 6 s in hover; the run reports loss of control, never a hang
duration_s: 9
seed: 84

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
    motor: {index: 0, thrust_scale: 0.0}

expect:
  - name: hovering before the fault
    metric: position_error
    window_s: [4, 6]
    max: 0.02
  - name: loss of control within 1 s of the fault
    metric: loss_of_control_delay
    max: 1.0
  - name: the dead motor's commands were changed (every RawCommand from the fault on)
    counter: plant.faults.entries.0.applied
    min: 100
  - name: the mixer saturated (the controller fought with three rotors)
    counter: controller.controller.mixer_saturated
    min: 1
