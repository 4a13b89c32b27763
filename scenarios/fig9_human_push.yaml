# fig9_human_push.yaml — the paper's Figure 9: with f_v = 0 a person pushes the hovering vehicle along
# x; the vehicle yields, the virtual mass follows, and the pair comes to rest at a new position.
#
# Set-up. Take-off from the floor to (0, 0, -1) m, interaction mode (f_v = 0) from t = 3.5 s, then a
# half-sine push of 4 N peak over 1 s at t = 4.5 s, measured by the hand tool's F/T sensor (ATI
# Mini40-class, on the instrument bus; recorded, never read by the controller).
#
# Closed form (eq. 20 integrated over the push). Along x, with the airframe's linear drag c:
#   m   ẍ   + (K_d^r + c) ẋ   + K_p^r (x − x_v) = f_push(t)
#   m_v ẍ_v +  K_d^v      ẋ_v + K_p^v (x_v − x) = 0           (f_v = 0, no anchor on x)
# Multiply the first line by K_p^v and the second by K_p^r and add: the spring terms cancel,
#   K_p^v m ẍ + K_p^v (K_d^r + c) ẋ + K_p^r m_v ẍ_v + K_p^r K_d^v ẋ_v = K_p^v f_push.
# Integrate from rest before the push to rest after it (the velocity terms integrate to zero):
#   K_p^v (K_d^r + c) Δx + K_p^r K_d^v Δx_v = K_p^v I,   I = ∫ f_push dt.
# At rest the springs are relaxed, x = x_v, so Δx = Δx_v = Δ and
#   Δ = I / (K_d^r + c + (K_p^r / K_p^v) K_d^v).
# Here I = 2 · 4 N · 1 s / π = 2.546 N·s, K_d^r = K_d^v = 9.6 N·s/m, K_p^r = K_p^v, c = 0.2 N·s/m:
# Δ = 2.546 / 19.4 = 0.131 m. The harness computes the same from the run's own push force and
# gains (metric rest_displacement_error). The relative damping of the generic coupling (eq. 10)
# cancels in the same way, so the formula holds for both couplings.
#
# Bounds: the rest position within 10% of the closed form (the required bound; measured ≈ 1.4%: the
# quadratic drag, the attitude loop and the estimator are not in the closed form), and a
# displacement of at least 5 cm so a vehicle that ignores the push cannot pass.
name: fig9_human_push
description: the paper's Figure 9 — a person pushes the hovering vehicle; it yields to a new rest point
duration_s: 12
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
    start_s: 4.5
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
  - t_s: 3.5
    mode: interaction
    f_v_W_N: [0.0, 0.0, 0.0]

expect:
  - metric: rest_displacement_error
    window_s: [9, 12]
    max: 0.10
  - metric: rest_displacement
    window_s: [9, 12]
    min: 0.05
