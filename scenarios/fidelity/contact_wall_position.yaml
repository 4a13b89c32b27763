# contact_wall_position.yaml — the steady contact force does not depend on where the wall is or
# which way it faces: the plate 0.95 m or 1.95 m ahead, behind the vehicle, to its side, and at 45°
# (the vehicle faces it, yaw 0, π, π/2, π/4, and pushes along its normal with |f_v| = 2 N,
# K_p^r = K_p^v), five seeds, on contact_base.yaml (30 s of steady contact per run, within 1% of 2 N).
#
# Across runs: the same steady force wherever the wall is, within 2% (a ratio of two runs, each within 1%).
#
# The longer tier (25 runs; contact_ci.yaml runs the far plate in CI):
# hil sweep scenarios/fidelity/contact_wall_position.yaml --out runs/contact_wall_position --jobs 2
sweep:
  name: contact_wall_position
  description: steady contact force for walls ahead, further, behind, beside and at 45 deg; 5 seeds
  base: contact_base.yaml
  combine: zip
  parameters:
    - key: walls[1].point_W_m
      label: wall
      values: [[0.95, 0, 0], [1.95, 0, 0], [-0.95, 0, 0], [0, 0.95, 0], [0.67175144, 0.67175144, 0]]
    - key: walls[1].normal_W
      label: normal
      values: [[-1, 0, 0], [-1, 0, 0], [1, 0, 0], [0, -1, 0], [-0.70710678, -0.70710678, 0]]
    - key: initial.p_WB_W_m
      label: start
      values: [[0.5, 0, -0.1], [1.5, 0, -0.1], [-0.5, 0, -0.1], [0, 0.5, -0.1], [0.35355339, 0.35355339, -0.1]]
    - key: initial.rpy_deg
      label: heading
      values: [[0, 0, 0], [0, 0, 0], [0, 0, 180], [0, 0, 90], [0, 0, 45]]
    - key: ground_station[0].p_ref_W_m
      label: hold
      values: [[0.5, 0, -1], [1.5, 0, -1], [-0.5, 0, -1], [0, 0.5, -1], [0.35355339, 0.35355339, -1]]
    - key: ground_station[0].yaw_rad
      label: yaw
      values: [0.0, 0.0, 3.14159265, 1.57079633, 0.78539816]
    - key: ground_station[1].f_v_W_N
      label: fv
      values: [[2, 0, 0], [2, 0, 0], [-2, 0, 0], [0, 2, 0], [1.41421356, 1.41421356, 0]]
  seeds: {count: 5, start: 1}
  checks:
    - name: the same steady force wherever the wall is
      metric: steady contact force
      scales_as: {}
      tol: 0.02   # a ratio of two runs, each within 1% of the closed form
  plot:
    axis: x
    force: ft0_fz_N
