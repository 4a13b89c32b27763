# delay_tolerated.yaml — fig8_wall_contact.yaml with every mocap pose 40 ms late: within the
# tolerance, the contact task passes with the same bounds.
#
# Set-up. The paper's Figure 8 (fig8_wall_contact.yaml: hover, then f_v = 1 N along x onto a plate
# at x = 0.95 m, contact force (K_p^r/K_p^v)|f_v| = 2 N) with the plant's bus adapter holding every
# MocapPose transfer 40 ms before it goes out: a pose is 50 ms old when it arrives (10 ms capture
# latency + 40 ms).
#
# The tolerance. The estimator fuses a pose at its capture time through a history of past IMU
# samples (est.mocap_max_age = 200 ms of it), so a late pose costs nothing while it is younger
# than the mocap_silence bound: the newest pose must be under fs.mocap_timeout = 100 ms old when
# the next arrives one period (10 ms) later, so delays up to 100 - 10 - 10 = 80 ms are tolerated
# (delay_beyond.yaml shows 150 ms: the failsafe). Within it the closed loop sees only the position
# estimate's own delay-free propagation: same bounds as fig8 (measured: docs/faults.md).
name: delay_tolerated
description: fig8 with every mocap pose 40 ms late (within the 80 ms tolerance) still passes
duration_s: 25
seed: 86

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
  - at_s: 0.0
    frames: {message: mocap, action: delay, delay_s: 0.04}

expect:
  - name: steady contact force within 5% of (K_p^r/K_p^v)|f_v|
    metric: contact_force_error
    window_s: [20, 25]
    max: 0.05
  - name: no loss of contact after settling
    metric: contact_losses
    window_s: [18, 25]
    max: 0
  - name: penetration below 1 mm
    metric: max_penetration
    max: 0.001
  - name: settles within 6 s of the impact
    metric: settling_time
    window_s: [20, 25]
    max: 6.0
  - name: force estimate within 0.15 N of the F/T sensor
    metric: force_estimate_error
    window_s: [20, 25]
    max: 0.15
  - name: every pose was held 40 ms (none dropped for want of room)
    counter: plant.faults.entries.0.pool_full
    equals: 0
  - name: no mocap_silence (the delay is within the tolerance)
    metric: ctl_failsafe_reason
    stat: max
    window_s: [2, 25]
    max: 0
