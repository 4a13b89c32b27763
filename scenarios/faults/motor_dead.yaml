# motor_dead.yaml — one motor dies in hover: a quadrotor cannot fly on three rotors. The controller
# must see the rotor lost and stop all of them, rather than fight on and roll over; the run must
# complete and never hang.
#
# Set-up. hover.yaml's take-off to (0, 0, -1) m; at t = 6 s motor 0 (the front rotor, ESC 20) stops
# turning whatever it is commanded (thrust scale 0). Its ESC still answers, and its Status reports
# the speed the motor has: it spins down (0.025 s time constant) to 0 rpm.
#
# Expected (docs/controller.md, "Failsafes": an ESC reporting a speed below fs.rotor_lost_ratio =
# 0.5 of the speed it is commanded, in every Status for fs.rotor_lost_time = 0.1 s => disarm). The
# Status comes at 20 Hz: the first one after the fault that shows the dead rotor (at most 50 ms +
# the spin-down below half speed, 17 ms) starts the count, so the failsafe engages within
# 0.1 + 0.05 + 0.02 = 0.17 s (bound 0.2 s), reason rotor_lost, action disarm. The disarmed
# controller commands zero, the other motors stop within their time constant, and the vehicle falls
# from 1 m nearly level: it tilts less than 60 degrees before it touches down (about 4 m/s: a fall).
#
# Without the failsafe (the controller before it): the mixer saturated fighting with three rotors,
# the vehicle rolled over (tilt above 60 degrees 0.50 s after the fault) and crashed upside down.
name: motor_dead
description: motor 0 dies at t = 6 s in hover; rotor_lost => disarm within 0.2 s, the vehicle falls level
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
  - name: rotor_lost engages within 0.2 s of the fault
    metric: failsafe_delay
    reason: rotor_lost
    action: disarm
    max: 0.2
  - name: disarmed within 0.2 s of the fault
    metric: disarm_delay
    max: 0.2
  - name: every motor stopped within 0.25 s of the fault
    metric: motors_off_delay
    max: 0.25
  - name: no roll-over in the air (tilt below 60 degrees until the touchdown)
    metric: loss_of_control_delay
    min: 0.4
  - name: the dead motor's commands were changed until the disarm
    counter: plant.faults.entries.0.applied
    min: 50
