# expect-end: controller stalled
# Supervision: SIGSTOP to hil-controller at t = 2 s of a hover; the run must end with "controller stalled", name the
# process and the time, and leave a complete, parseable bus log up to that moment.
name: controller_hang
duration_s: 6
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
harness:
  stall_timeout_s: 1.0
faults:
  - at_s: 2.0
    process: controller
    signal: STOP
