# fig4_mass_ratio.yaml — the paper's Figure 4 on the quadrotor: the virtual mass shapes the
# transient, not the steady contact force. A sweep (hil sweep) over fig8_wall_contact.yaml.
#
# Claim. The steady state of eq. 20 holds no mass: |f_ext| = (K_p^r / K_p^v) |f_v| = (14.4 / 7.2) * 1 N
# = 2 N (fig8's gains) for m_v/m_uav = 0.1, 1, 10 (vm.x.mass = 0.16, 1.6, 16 kg with the 1.6 kg
# vehicle). The mass only sets how the pair gets there: the virtual mass starts with the time
# constant m_v / K_d^v = 0.017, 0.17 and 1.7 s, and once the vehicle rests on the plate it rings on
# its spring at sqrt(K_p^v / m_v) with damping ratio K_d^v / (2 sqrt(K_p^v m_v)): for m_v = 16 kg
# that is 0.67 rad/s at 0.45, an overshoot of the virtual mass (0.73 m against 0.69 m at rest) and of
# the force (2.5 N), and about 10 s to settle; the two lighter masses are overdamped there.
#
# What is checked across runs (the sweep checks): the same steady force in every run within 2%
# (measured 0.7% at seed 8, at most 0.7% over seeds 1-4; the heavy mass is still 0.3% high at 27 s),
# and a later impact (first contact with the plate) for a heavier virtual mass, by at least 0.05 s
# from each ratio to the next: measured 13.44, 13.54 and 14.54 s. On this vehicle the drift to the
# wall is set by the damping (all three share K_p^r f_v / (K_p^v K_d^r + K_p^r K_d^v) = 0.069 m/s),
# so the two light masses differ only by their start-up lag; the paper's 8 g masses on a soft wall
# spread further apart (hil bench1d reproduces those).
#
# Per run: fig8's bounds over the last 5 s of a 32 s run (the slowest settles by about 24 s), except
# the settling time, whose bound is 12 s here (measured 4.2, 3.7 and 9.5 s): 6 s is fig8's m_v = m.
#
# hil sweep scenarios/fig4_mass_ratio.yaml --out runs/fig4   (3 runs, about 10 s on 2 cores)
sweep:
  name: fig4_mass_ratio
  description: the paper's Figure 4 on the quadrotor — the same steady force for m_v/m = 0.1, 1, 10, different transients
  base: fig8_wall_contact.yaml
  parameters:
    - key: controller.vm.x.mass
      label: mv
      values: [0.16, 1.6, 16.0]
  set:
    controller.imp.x.kp: 14.4
    controller.vm.x.stiffness: 7.2
    duration_s: 32
    expect[metric=contact_force_error].window_s: [27, 32]
    expect[metric=contact_losses].window_s: [25, 32]
    expect[metric=force_estimate_error].window_s: [27, 32]
    expect[metric=settling_time].window_s: [27, 32]
    expect[metric=settling_time].max: 12
    expect[metric=settling_time].name: settles within 12 s of the impact
  expect:
    - name: steady contact force
      metric: contact_force
      window_s: [27, 32]
      min: 1.0
    - name: impact time
      metric: contact_time
      window_s: [5, 32]
      max: 20
  checks:
    - name: the same steady force for every m_v
      metric: steady contact force
      scales_as: {}
      tol: 0.02
    - name: a heavier virtual mass reaches the wall later
      metric: impact time
      increases_with: mv
      min_step: 0.05
  plot:
    axis: x
    force: ft0_fz_N
