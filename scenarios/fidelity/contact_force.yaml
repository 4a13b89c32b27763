# contact_force.yaml — the steady contact force over the virtual force's range: f_v from 0.25 N to
# 4.2 N (just under the vehicle's contact-force capacity, 4.24 N: `hil-controller --print-params`) at
# K_p^r = K_p^v, five seeds, on contact_base.yaml (30 s of steady contact per run: the mean F/T
# force within 1% of (K_p^r/K_p^v)|f_v|, the force estimate within 3% RMS of the F/T truth).
#
# Across runs: the steady force scales as f_v within 2% (a ratio of two runs, each within 1%).
#
# The longer tier (35 runs, docs/controller.md "Fidelity"; contact_ci.yaml runs a subset in CI):
# hil sweep scenarios/fidelity/contact_force.yaml --out runs/contact_force --jobs 2
sweep:
  name: contact_force
  description: steady contact force for f_v from 0.25 N to 4.2 N (K_p^r = K_p^v); 5 seeds
  base: contact_base.yaml
  parameters:
    - key: ground_station[1].f_v_W_N[0]
      label: fv
      values: [0.25, 0.5, 1.0, 2.0, 3.0, 4.0, 4.2]
  seeds: {count: 5, start: 1}
  checks:
    - name: steady forces scale as the closed form f_v
      metric: steady contact force
      scales_as: {fv: 1}
      tol: 0.02   # a ratio of two runs, each within 1% of the closed form
  plot:
    axis: x
    force: ft0_fz_N
