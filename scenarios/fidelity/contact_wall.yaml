# contact_wall.yaml — the steady contact force does not depend on the wall: its stiffness over the
# documented range, 2e3 to 5e4 N/m (the plant refuses sqrt(k/m_eff) dt > 1: 9.4e4 N/m at 1 kHz for
# the probe's smallest effective mass, 0.094 kg), at f_v = 2 N, K_p^r = K_p^v, five seeds, on
# contact_base.yaml (30 s of steady contact per run, within 1% of the closed form 2 N).
#
# Across runs: the same steady force for every stiffness, within 2% (a ratio of two runs, each within 1%).
#
# The longer tier (25 runs; contact_ci.yaml runs the ends in CI):
# hil sweep scenarios/fidelity/contact_wall.yaml --out runs/contact_wall --jobs 2
sweep:
  name: contact_wall
  description: steady contact force for wall stiffness 2e3 to 5e4 N/m at f_v = 2 N; 5 seeds
  base: contact_base.yaml
  parameters:
    - key: walls[1].stiffness_N_per_m
      label: k
      values: [2.0e3, 5.0e3, 1.0e4, 2.0e4, 5.0e4]
  set:
    ground_station[1].f_v_W_N[0]: 2.0
  seeds: {count: 5, start: 1}
  checks:
    - name: the same steady force for every wall stiffness
      metric: steady contact force
      scales_as: {}
      tol: 0.02   # a ratio of two runs, each within 1% of the closed form
  plot:
    axis: x
    force: ft0_fz_N
