name: fig8_wall_contact
description: the paper's Figure 8 — f_v drives the vehicle onto a wall and holds a contact force
duration_s: 25
seed: 8

vehicle:
  extra_contact_points_B_m: [[0.15, 0.15, 0.10], [0.15, -0.15, 0.10], [-0.15, 0.15, 0.10], [-0.15, -0.15, 0.10]]

initial:
  p_WB_W_m: [0.0, 0.0, -0.1]

walls:
  - name: floor
    point_W_m: [0.0, 0.0, 0.0]
    normal_W: [0.0, 0.0, -1.0]
  - name: plate
    point_W_m: [0.95, 0.0, 0.0]
    normal_W: [-1.0, 0.0, 0.0]
    ft_sensor:
      rate_hz: 500

controller:
  vm:
    x: {stiffness: 7.2}

ground_station:
  - t_s: 0.5
    arm: true
    mode: hold
    p_ref_W_m: [0.0, 0.0, -1.0]
    yaw_rad: 0.0
  - t_s: 5.0
    mode: interaction
    f_v_W_N: [1.0, 0.0, 0.0]

expect:
  - metric: contact_force_error
    window_s: [20, 25]
    max: 0.05
  - metric: contact_losses
    window_s: [18, 25]
    max: 0
  - metric: max_penetration
    max: 0.002
  - metric: force_estimate_error
    window_s: [20, 25]
    max: 0.3
