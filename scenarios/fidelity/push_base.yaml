# push_base.yaml — the base of the rest-displacement sweeps (push_*.yaml here): a person pushes the
# hovering vehicle, which yields and comes to rest; the rest position is judged against the closed
# form over 30 s.
#
# Set-up. fig9's: take-off from the floor to (0, 0, -1) m, interaction mode with f_v = 0 from
# t = 3.5 s (no anchor on x, y: the paper's law), a push at t = 4.5 s applied at the centre of mass
# and measured by the hand tool's F/T sensor (recorded, never read by the controller). Here a step of
# 2.5 N for 1 s; the sweeps replace it by a ramp, a half sine and a recorded profile
# (push_hand.csv), all of impulse I = 2.5 N*s, along directions all round the horizontal plane. The
# pair is at rest again within 3 s; [9, 39] s is 30 s of rest.
#
# Closed form (fig9_human_push.yaml derives it from eq. 20): Δ = I / (K_d^r + c + (K_p^r/K_p^v)
# K_d^v) along the push = 2.5 / (9.6 + 0.2 + 9.6) = 0.129 m, computed by the metric
# rest_displacement_error from the run's own push force and gains.
#
# Bounds (docs/controller.md "Fidelity" has the measured values): the mean position over [9, 39] s
# within 3% of the closed form; no drift across the window (its first and last 5 s agree within 1 mm
# along the push, judged by the sweeps' checks through the same metric over the two windows).
name: push_base
description: a person pushes the hovering vehicle; 30 s of rest judged against the closed form
duration_s: 39
seed: 1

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
  - profile: step
    start_s: 4.5
    duration_s: 1.0
    magnitude_N: 2.5
    direction: [1.0, 0.0, 0.0]
    frame: world

ground_station:
  - t_s: 0.5
    arm: true
    mode: hold
    p_ref_W_m: [0.0, 0.0, -1.0]
    yaw_rad: 0.0
  - t_s: 3.5
    mode: interaction
    f_v_W_N: [0.0, 0.0, 0.0]

expect:
  - name: rest displacement within 3% of the closed form
    metric: rest_displacement_error
    window_s: [9, 39]
    max: 0.03
  - name: rest displacement
    metric: rest_displacement
    window_s: [9, 39]
    min: 0.05
  - name: rest displacement early in the rest
    metric: rest_displacement
    window_s: [9, 14]
    min: 0.05
  - name: rest displacement late in the rest
    metric: rest_displacement
    window_s: [34, 39]
    min: 0.05
