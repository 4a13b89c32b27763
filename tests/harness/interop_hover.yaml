# interop_hover.yaml: two seconds of hover.yaml's take-off, for the candump interoperability test
# (tests/harness/log_interop.py): a lockstep run on the embedded simbus whose bus.log the can-utils
# tools and python-can read. Its one expectation only says the run flew.
name: interop_hover
description: take off toward (0, 0, -1) m; the bus.log is what the interoperability test reads
duration_s: 2
seed: 3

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
  - name: lifted off the floor
    metric: p_z_m
    stat: min
    window_s: [1.5, 2]
    max: -0.15
