# push_all.yaml — rest displacement after a push, every profile along every direction: step (2.5 N
# for 1 s), ramp (3.125 N, 0.4 s rise, 1 s), half sine (3.927 N peak, 1 s) and a recorded hand push
# (push_hand.csv), each of impulse 2.5 N*s, along 8 directions 45° apart in the horizontal plane,
# five seeds, on push_base.yaml (30 s of rest per run: the mean position within 3% of
# I / (K_d^r + c + (K_p^r/K_p^v) K_d^v) = 0.129 m).
#
# Across runs: the same rest displacement for every profile and direction, within 6% (a ratio of two runs, each within 3%).
#
# The longer tier (160 runs; push_ci.yaml runs 20 in CI):
# hil sweep scenarios/fidelity/push_all.yaml --out runs/push_all --jobs 2
sweep:
  name: push_all
  description: rest displacement after a push, 4 profiles x 8 directions; 5 seeds
  base: push_base.yaml
  parameters:
    - key: pushes[0]
      label: push
      values:
        - {profile: step, start_s: 4.5, duration_s: 1.0, magnitude_N: 2.5, frame: world, direction: [1, 0, 0]}
        - {profile: step, start_s: 4.5, duration_s: 1.0, magnitude_N: 2.5, frame: world, direction: [0.70710678, 0.70710678, 0]}
        - {profile: step, start_s: 4.5, duration_s: 1.0, magnitude_N: 2.5, frame: world, direction: [0, 1, 0]}
        - {profile: step, start_s: 4.5, duration_s: 1.0, magnitude_N: 2.5, frame: world, direction: [-0.70710678, 0.70710678, 0]}
        - {profile: step, start_s: 4.5, duration_s: 1.0, magnitude_N: 2.5, frame: world, direction: [-1, 0, 0]}
        - {profile: step, start_s: 4.5, duration_s: 1.0, magnitude_N: 2.5, frame: world, direction: [-0.70710678, -0.70710678, 0]}
        - {profile: step, start_s: 4.5, duration_s: 1.0, magnitude_N: 2.5, frame: world, direction: [0, -1, 0]}
        - {profile: step, start_s: 4.5, duration_s: 1.0, magnitude_N: 2.5, frame: world, direction: [0.70710678, -0.70710678, 0]}
        - {profile: ramp, start_s: 4.5, duration_s: 1.0, ramp_s: 0.4, magnitude_N: 3.125, frame: world, direction: [1, 0, 0]}
        - {profile: ramp, start_s: 4.5, duration_s: 1.0, ramp_s: 0.4, magnitude_N: 3.125, frame: world, direction: [0.70710678, 0.70710678, 0]}
        - {profile: ramp, start_s: 4.5, duration_s: 1.0, ramp_s: 0.4, magnitude_N: 3.125, frame: world, direction: [0, 1, 0]}
        - {profile: ramp, start_s: 4.5, duration_s: 1.0, ramp_s: 0.4, magnitude_N: 3.125, frame: world, direction: [-0.70710678, 0.70710678, 0]}
        - {profile: ramp, start_s: 4.5, duration_s: 1.0, ramp_s: 0.4, magnitude_N: 3.125, frame: world, direction: [-1, 0, 0]}
        - {profile: ramp, start_s: 4.5, duration_s: 1.0, ramp_s: 0.4, magnitude_N: 3.125, frame: world, direction: [-0.70710678, -0.70710678, 0]}
        - {profile: ramp, start_s: 4.5, duration_s: 1.0, ramp_s: 0.4, magnitude_N: 3.125, frame: world, direction: [0, -1, 0]}
        - {profile: ramp, start_s: 4.5, duration_s: 1.0, ramp_s: 0.4, magnitude_N: 3.125, frame: world, direction: [0.70710678, -0.70710678, 0]}
        - {profile: half_sine, start_s: 4.5, duration_s: 1.0, magnitude_N: 3.92699082, frame: world, direction: [1, 0, 0]}
        - {profile: half_sine, start_s: 4.5, duration_s: 1.0, magnitude_N: 3.92699082, frame: world, direction: [0.70710678, 0.70710678, 0]}
        - {profile: half_sine, start_s: 4.5, duration_s: 1.0, magnitude_N: 3.92699082, frame: world, direction: [0, 1, 0]}
        - {profile: half_sine, start_s: 4.5, duration_s: 1.0, magnitude_N: 3.92699082, frame: world, direction: [-0.70710678, 0.70710678, 0]}
        - {profile: half_sine, start_s: 4.5, duration_s: 1.0, magnitude_N: 3.92699082, frame: world, direction: [-1, 0, 0]}
        - {profile: half_sine, start_s: 4.5, duration_s: 1.0, magnitude_N: 3.92699082, frame: world, direction: [-0.70710678, -0.70710678, 0]}
        - {profile: half_sine, start_s: 4.5, duration_s: 1.0, magnitude_N: 3.92699082, frame: world, direction: [0, -1, 0]}
        - {profile: half_sine, start_s: 4.5, duration_s: 1.0, magnitude_N: 3.92699082, frame: world, direction: [0.70710678, -0.70710678, 0]}
        - {profile: csv, start_s: 4.5, csv: push_hand.csv, frame: world, direction: [1, 0, 0]}
        - {profile: csv, start_s: 4.5, csv: push_hand.csv, frame: world, direction: [0.70710678, 0.70710678, 0]}
        - {profile: csv, start_s: 4.5, csv: push_hand.csv, frame: world, direction: [0, 1, 0]}
        - {profile: csv, start_s: 4.5, csv: push_hand.csv, frame: world, direction: [-0.70710678, 0.70710678, 0]}
        - {profile: csv, start_s: 4.5, csv: push_hand.csv, frame: world, direction: [-1, 0, 0]}
        - {profile: csv, start_s: 4.5, csv: push_hand.csv, frame: world, direction: [-0.70710678, -0.70710678, 0]}
        - {profile: csv, start_s: 4.5, csv: push_hand.csv, frame: world, direction: [0, -1, 0]}
        - {profile: csv, start_s: 4.5, csv: push_hand.csv, frame: world, direction: [0.70710678, -0.70710678, 0]}
  seeds: {count: 5, start: 1}
  checks:
    - name: the same rest displacement for every profile and direction (equal impulses)
      metric: rest displacement
      scales_as: {}
      tol: 0.06   # a ratio of two runs, each within 3% of the closed form
  plot:
    axis: x
    force: hand_fx_N
