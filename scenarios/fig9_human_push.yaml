name: fig9_human_push
description: the paper's Figure 9 — a person pushes the hovering vehicle; it yields to a new rest point
duration_s: 20
seed: 9

vehicle:
  extra_contact_points_B_m: [[0.15, 0.15, 0.10], [0.15, -0.15, 0.10], [-0.15, 0.15, 0.10], [-0.15, -0.15, 0.10]]

initial:
  p_WB_W_m: [0.0, 0.0, -0.1]

walls:
  - name: floor
    point_W_m: [0.0, 0.0, 0.0]
    normal_W: [0.0, 0.0, -1.0]

hand_ft_sensor:
  rate_hz: 500
  frame: world

pushes:
  - profile: half_sine
    start_s: 8.0
    duration_s: 1.0
    magnitude_N: 4.0
    direction: [1.0, 0.0, 0.0]
    frame: world

ground_station:
  - t_s: 0.5
    arm: true
    mode: hold
    p_ref_W_m: [0.0, 0.0, -1.0]
    yaw_rad: 0.0
  - t_s: 5.0
    mode: interaction
    f_v_W_N: [0.0, 0.0, 0.0]

expect:
  - metric: rest_displacement_error
    window_s: [16, 20]
    max: 0.10
  - metric: rest_displacement
    window_s: [16, 20]
    min: 0.05
