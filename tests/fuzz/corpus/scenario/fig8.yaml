# fig8_wall_contact.yaml — the paper's Figure 8: a virtual force f_v drives the vehicle onto a wall,
# and the vehicle then holds a contact force set by the virtual mass's gains, without a force sensor.
#
# Set-up. The vehicle takes off from the floor (a horizontal wall at z = 0) and holds (0, 0, -1) m.
# At t = 5 s the ground station switches to interaction mode with f_v = (1, 0, 0) N. The wall plate
# stands at x = 0.95 m with its normal toward the vehicle; the contact probe F_e is 0.40 m ahead of
# the centre of mass, so the vehicle itself stops at x ≈ 0.55 m, where the paper's vehicle stopped.
# The plate carries an ATI-Mini40-class F/T sensor on the instrument bus, which is recorded and
# scored but never read by the controller (as in the paper).
#
# Closed form. At rest eq. 20 gives K_p^r (p_r - p_v) = f_ext and K_p^v (p_v - p_r) = f_v per axis,
# so the contact force is |f_ext| = (K_p^r / K_p^v) |f_v| = (14.4 / 7.2) * 1 N = 2 N here (K_p^v on
# x is halved from the preset to make the ratio visible). The pair drifts toward the wall at about
# K_p^r f_v / (K_p^v K_d^r + K_p^r K_d^v) = 0.07 m/s, so the impact comes near t = 13.5 s, and the
# virtual mass settles 1/7.2 = 0.139 m inside the wall.
#
# The contact. Hunt–Crossley with k = 1e4 N/m and a lossy λ = 3e5 N·s/m² (a padded probe tip: the
# restitution at the 7 cm/s impact is about 0). With the plant's default λ = 1.5e4 (restitution
# ≈ 0.5 at 0.5 m/s) the vehicle bounces on the plate for seconds before it settles; the paper's
# vehicle touched through a compliant structure.
#
# Bounds. Steady force within 5% of the closed form (the required bound; measured ≈ 0.9%): the
# attitude loop's integral removes the steady attitude error the contact moment would cause (the
# probe pushes 5 cm off the centre of mass when the vehicle tilts 8°; with PD alone that tilts the
# thrust by ~1° and biases the force by 10%). No loss of contact once settled (t >= 18 s). The
# penetration stays below 1 mm (2 N / 1e4 N/m = 0.2 mm at rest; the impact adds a little). Settling
# (first contact to the force staying within 5%) under 6 s (measured ≈ 4 s, the virtual mass's own
# approach). The controller's force estimate (eq. 19) within 0.15 N RMS of the F/T reading: the
# sensor's own noise is 0.04 N and the state is sampled at 50 Hz.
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
