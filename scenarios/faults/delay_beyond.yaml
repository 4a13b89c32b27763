# delay_beyond.yaml — fig8_wall_contact.yaml, and at t = 20 s (in steady contact) every mocap pose
# becomes 150 ms late: beyond the tolerance, the failsafe takes over, not divergence.
#
# Set-up. As fig8 (a 2 N contact on the plate at x = 0.95 m from t ~ 15 s); from t = 20 s the plant's
# bus adapter holds every MocapPose transfer 150 ms (a pose then arrives 160 ms old).
#
# Expected. delay_tolerated.yaml derives the tolerance: 80 ms. Past it, no pose arrives for 150 ms
# and the newest is older than fs.mocap_timeout = 100 ms, so mocap_silence engages (land) at most
# 100 ms + one IMU period after the delay starts (the last pose before it is 10 ms old; measured:
# 82 ms). The late poses that follow are still fused (under est.mocap_max_age = 200 ms), but they
# are 160 ms old, so the reason stays active and its action holds: the vehicle leaves the wall and
# lands, touching the floor gently (under 1 m/s), disarms by land detection, and never loses
# control (|q_y| stays under 0.09, about 10 degrees; it pitched 8 degrees into the wall in contact).
name: delay_beyond
description: fig8, then every mocap pose 150 ms late from t = 20 s; mocap_silence => land, no divergence
duration_s: 30
seed: 87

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
    stiffness_N_per_m: 1.0e4
    damping_N_s_per_m2: 3.0e5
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

faults:
  - at_s: 20.0
    frames: {message: mocap, action: delay, delay_s: 0.15}

expect:
  - name: in steady contact before the fault (as fig8)
    metric: contact_force_error
    window_s: [17, 20]
    max: 0.05
  - name: mocap_silence engages within 102 ms of the delay
    metric: failsafe_delay
    reason: mocap_silence
    action: land
    max: 0.102
  - name: no loss of control
    metric: q_y
    stat: max_abs
    window_s: [20, 30]
    max: 0.09
  - name: a gentle touchdown
    metric: touchdown_speed
    max: 1.0
  - name: landed and disarmed within 6 s
    metric: disarm_delay
    max: 6.0
