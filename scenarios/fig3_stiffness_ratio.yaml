# fig3_stiffness_ratio.yaml — the paper's Figure 3 on the quadrotor: the steady contact force is set
# by the ratio of the two springs, not by the wall. A sweep (hil sweep) over fig8_wall_contact.yaml.
#
# Claim. At rest, eq. 20 gives K_p^r (p_r - p_v) = f_ext and K_p^v (p_v - p_r) = f_v per axis, so the
# vehicle presses on the wall with |f_ext| = (K_p^r / K_p^v) |f_v|, and the virtual mass rests
# |f_v| / K_p^v inside the wall. With K_p^r = 14.4 N/m (imp.x.kp, set below so the sweep does not
# depend on the preset) and f_v = 1 N (fig8), K_p^v/K_p^r = 0.5, 1, 2 (vm.x.stiffness = 7.2, 14.4,
# 28.8 N/m) must give 2, 1 and 0.5 N, and the virtual mass 0.139, 0.069 and 0.035 m past the plate.
#
# Set-up: fig8 unchanged (plate at x = 0.95 m, probe 0.40 m ahead, the vehicle stops at x = 0.55 m)
# but longer. The pair drifts to the wall at K_p^r f_v / (K_p^v K_d^r + K_p^r K_d^v): 0.069, 0.052
# and 0.035 m/s, so the stiffest virtual spring reaches the plate last (t = 21.3 s, measured); the
# run lasts 32 s and every window of fig8 moves to the end, [27, 32] s (the contact-loss window to
# [25, 32] s: the 3–7 cm/s impacts bounce once, two spikes 0.3 s apart, then the contact holds).
#
# Bounds, per run (fig8's, on every run): the steady force within 5% of its own closed form (the
# required bound; measured 0.6%, 0.9%, 1.6% at seed 8, at most 1.3% over seeds 1-4), no loss of
# contact, penetration below 1 mm, the force estimate within 0.15 N RMS of the F/T sensor (measured
# 0.05-0.06 N). fig8's settling bound (the force within 5% of its final value within 6 s) cannot
# hold here: the contact wobbles by about 0.02 N RMS at every force (plant truth), 4% of the 0.5 N
# run, so the 5% band is left again and again. It is replaced by what it is meant to show, a steady
# force: its standard deviation over [27, 32] s below 0.05 N (measured 0.018-0.021 N).
#
# Across runs (the sweep check): the ratio of each run's steady force to the first run's must be the
# closed form's, (K_p^v,0 / K_p^v,i), within 3%. Common biases cancel in a ratio; what is left is the
# slow wobble, which a 5 s mean does not average away: measured 1.0% at seed 8, 1.75% over seeds 1-4
# (the reference run carries its own error too).
#
# hil sweep scenarios/fig3_stiffness_ratio.yaml --out runs/fig3   (3 runs, about 10 s on 2 cores)
sweep:
  name: fig3_stiffness_ratio
  description: the paper's Figure 3 on the quadrotor — steady contact force (K_p^r/K_p^v)|f_v| for K_p^v/K_p^r = 0.5, 1, 2
  base: fig8_wall_contact.yaml
  parameters:
    - key: controller.vm.x.stiffness
      label: kpv
      values: [7.2, 14.4, 28.8]
  set:
    controller.imp.x.kp: 14.4
    duration_s: 32
    expect[metric=contact_force_error].window_s: [27, 32]
    expect[metric=contact_losses].window_s: [25, 32]
    expect[metric=force_estimate_error].window_s: [27, 32]
    expect[metric=settling_time]:
      name: the contact force holds steady (std below 0.05 N)
      metric: wall1_fn_N
      stat: std
      window_s: [27, 32]
      max: 0.05
  expect:
    - name: steady contact force
      metric: contact_force
      window_s: [27, 32]
      min: 0.25
  checks:
    - name: steady forces in the ratio of the closed form (K_p^r/K_p^v)|f_v|
      metric: steady contact force
      scales_as: {kpv: -1}
      tol: 0.03
  plot:
    axis: x
    force: ft0_fz_N
