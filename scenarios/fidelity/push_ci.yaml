# push_ci.yaml — the rest-displacement sweep of CI: the four push profiles of push_all.yaml (step,
# ramp, half sine, a recorded hand push; each of impulse 2.5 N*s), each along its own direction of
# the horizontal plane (0°, 135°, 270°, 45°), five seeds each, on push_base.yaml (30 s of rest per
# run: the mean position within 3% of the closed form I / (K_d^r + c + (K_p^r/K_p^v) K_d^v)).
#
# Across runs: the same rest displacement for every profile and direction (equal impulses), within 6% (a ratio of two runs, each within 3%).
#
# hil sweep scenarios/fidelity/push_ci.yaml --out runs/push_ci --jobs 2
sweep:
  name: push_ci
  description: rest displacement after a push, CI subset — step, ramp, half sine, CSV, four directions; 5 seeds
  base: push_base.yaml
  parameters:
    - key: pushes[0]
      label: push
      values:
        - {profile: step, start_s: 4.5, duration_s: 1.0, magnitude_N: 2.5, frame: world, direction: [1, 0, 0]}
        - {profile: ramp, start_s: 4.5, duration_s: 1.0, ramp_s: 0.4, magnitude_N: 3.125, frame: world, direction: [-0.70710678, 0.70710678, 0]}
        - {profile: half_sine, start_s: 4.5, duration_s: 1.0, magnitude_N: 3.92699082, frame: world, direction: [0, -1, 0]}
        - {profile: csv, start_s: 4.5, csv: push_hand.csv, frame: world, direction: [0.70710678, 0.70710678, 0]}
  seeds: {count: 5, start: 1}
  checks:
    - name: the same rest displacement for every profile and direction (equal impulses)
      metric: rest displacement
      scales_as: {}
      tol: 0.06   # a ratio of two runs, each within 3% of the closed form
  plot:
    axis: x
    force: hand_fx_N
