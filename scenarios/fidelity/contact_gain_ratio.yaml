# contact_gain_ratio.yaml — the steady contact force over the gain ratio: K_p^r/K_p^v from 0.25 to 4
# (K_p^v = 57.6 ... 3.6 N/m with K_p^r = 14.4 N/m) at f_v = 1 N, five seeds, on contact_base.yaml
# (30 s of steady contact per run: within 1% of (K_p^r/K_p^v)|f_v|, 0.25 N to 4 N).
#
# Across runs: the steady force scales as 1/K_p^v within 2% (a ratio of two runs, each within 1%; the paper's Figure 3, over a 16:1 range).
#
# The longer tier (25 runs; contact_ci.yaml runs its ends in CI):
# hil sweep scenarios/fidelity/contact_gain_ratio.yaml --out runs/contact_gain_ratio --jobs 2
sweep:
  name: contact_gain_ratio
  description: steady contact force for K_p^r/K_p^v from 0.25 to 4 at f_v = 1 N; 5 seeds
  base: contact_base.yaml
  parameters:
    - key: controller.vm.x.stiffness
      label: kpv
      values: [57.6, 28.8, 14.4, 7.2, 3.6]
  seeds: {count: 5, start: 1}
  checks:
    - name: steady forces scale as the closed form 1/K_p^v
      metric: steady contact force
      scales_as: {kpv: -1}
      tol: 0.02   # a ratio of two runs, each within 1% of the closed form
  plot:
    axis: x
    force: ft0_fz_N
