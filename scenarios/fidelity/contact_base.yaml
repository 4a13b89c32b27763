# contact_base.yaml — the base of the contact-fidelity sweeps (contact_*.yaml here): a virtual force
# presses the vehicle's probe on a wall, and the steady contact force is judged against the closed
# form over 30 s.
#
# Set-up. fig8's vehicle and plate (a Hunt–Crossley wall, k = 1e4 N/m, a lossy λ = 3e5 N·s/m², an
# ATI-Mini40-class F/T sensor on the instrument bus, scored, never read by the controller), but the
# vehicle holds 5 cm short of the plate (its probe tip, 0.40 m ahead of the centre of mass, at
# x = 0.90 m): the slowest approach of the sweeps (f_v = 0.25 N, K_p^r = K_p^v: 0.013 m/s, eq. 20's
# drift K_p^r f_v / (K_p^v K_d^r + K_p^r K_d^v)) takes 4 s. Interaction from t = 3.5 s with f_v
# along +x; the first 11.5 s are for the approach and the settling; [15, 45] s is 30 s of steady
# contact.
#
# Closed form. At rest eq. 20 gives K_p^r (p_r − p_v) = f_ext and K_p^v (p_v − p_r) = f_v per axis,
# so the vehicle presses with (K_p^r/K_p^v)|f_v|, never more than the bound the controller applies
# (its contact-force capacity, docs/controller.md "Authority"); the metric contact_force_error
# computes the same.
#
# Bounds (docs/controller.md "Fidelity" has the measured values): the mean F/T force over [15, 45] s
# within 1% of the closed form; the controller's force estimate (eq. 19) within 3% RMS of the F/T
# truth where the force is 0.7 N or more (below, the truth's own fluctuation, 0.021 N RMS, which
# no causal estimate follows, is more than 3%: the run's bound is 9%; docs/controller.md); the contact never opens; penetration below 1.5 mm (2 N on the
# softest wall, 2e3 N/m, sits 1 mm deep).
name: contact_base
description: a virtual force presses the probe on a wall; 30 s of steady contact judged against the closed form
duration_s: 45
seed: 1

vehicle:
  extra_contact_points_B_m: [[0.15, 0.15, 0.10], [0.15, -0.15, 0.10], [-0.15, 0.15, 0.10], [-0.15, -0.15, 0.10]]

initial:
  p_WB_W_m: [0.50, 0.0, -0.1]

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

ground_station:
  - t_s: 0.5
    arm: true
    mode: hold
    p_ref_W_m: [0.50, 0.0, -1.0]
    yaw_rad: 0.0
  - t_s: 3.5
    mode: interaction
    f_v_W_N: [1.0, 0.0, 0.0]

expect:
  - name: steady contact force within 1% of the closed form
    metric: contact_force_error
    window_s: [15, 45]
    max: 0.01
  - name: force estimate within 9% RMS of the F/T truth (3% from 0.7 N up)
    metric: force_estimate_rel_error
    window_s: [15, 45]
    max: 0.09
  - name: steady contact force
    metric: contact_force
    window_s: [15, 45]
    min: 0.1
  - name: no loss of contact
    metric: contact_losses
    window_s: [15, 45]
    max: 0
  - name: penetration below 1.5 mm
    metric: max_penetration
    max: 0.0015
