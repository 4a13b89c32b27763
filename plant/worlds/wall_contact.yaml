# The paper's Figure 8 set-up as a plant world: the vehicle starts on its feet on the floor, takes off
# to 1 m, 15 cm short of a wall at x = 0.55 m (its probe tip at 0.40 m ahead of the CoM); the wall's
# F/T sensor measures the contact, and the scripted ground station arms, holds, then pushes the
# virtual mass toward the wall with f_v. (The controller arms only once it has heard every sensor and
# ESC, so a vehicle started in the air would fall until then: hence the floor.)
# Run alone:  hil-plant --world plant/worlds/wall_contact.yaml ...   (every key: docs/plant.md)
seed: 7
duration_s: 20

physics:
  dt_us: 1000
  gravity_m_s2: 9.80665   # the shared vehicle preset (standard gravity)

vehicle:
  preset: pelican
  mass_kg: 1.6
  probe_B_m: [0.40, 0.0, 0.0]
  extra_contact_points_B_m: [[0.15, 0.15, 0.10], [0.15, -0.15, 0.10], [-0.15, 0.15, 0.10], [-0.15, -0.15, 0.10]]

initial:
  p_WB_W_m: [0.0, 0.0, -0.1]
  rpy_deg: [0.0, 0.0, 0.0]

walls:
  - name: plate
    point_W_m: [0.55, 0.0, 0.0]
    normal_W: [-1.0, 0.0, 0.0]
    stiffness_N_per_m: 1.0e4
    damping_N_s_per_m2: 1.5e4
    exponent: 1.0
    friction_mu: 0.3
    ft_sensor:
      rate_hz: 500
      bandwidth_hz: 100
  - name: floor
    point_W_m: [0.0, 0.0, 0.0]
    normal_W: [0.0, 0.0, -1.0]

hand_ft_sensor:
  rate_hz: 500
  frame: world

pushes:
  - profile: half_sine
    start_s: 16.0
    duration_s: 1.0
    magnitude_N: 2.0
    direction: [0.0, 1.0, 0.0]
    frame: world
    point_B_m: [0.0, 0.0, 0.0]
  - profile: csv
    start_s: 18.0
    csv: push_example.csv
    direction: [1.0, 0.0, 0.0]

imu:
  rate_hz: 500

mocap:
  rate_hz: 100
  latency_s: 0.01

esc:
  timeout_s: 0.2
  status_rate_hz: 20

ground_station:
  - t_s: 0.5
    arm: true
    mode: hold
    p_ref_W_m: [0.0, 0.0, -1.0]
    yaw_rad: 0.0
  - t_s: 5.0
    mode: interaction
    f_v_W_N: [0.5, 0.0, 0.0]
    force_limit_N: 10.0
  - t_s: 15.0
    f_v_W_N: [0.0, 0.0, 0.0]
