# contact_point.yaml — the steady contact force does not depend on where the probe is on the
# airframe, within the documented range (docs/controller.md "Authority": the contact moment must
# fit the rotors and the attitude integral, and the probe's pushing makes a negative spring on yaw
# and pitch that the attitude loop must out-stiff): probe tips 0.3 to 0.5 m ahead of the centre of
# mass, 0.1 m above and below it, 2 cm to the side, at f_v = 2 N, K_p^r = K_p^v, five seeds, on
# contact_base.yaml (the controller is told the same point, vehicle.contact_*; 30 s of steady
# contact per run, within 1% of 2 N).
#
# Across runs: the same steady force wherever the probe is, within 2% (a ratio of two runs, each within 1%).
#
# The longer tier (30 runs; contact_ci.yaml runs two in CI):
# hil sweep scenarios/fidelity/contact_point.yaml --out runs/contact_point --jobs 2
sweep:
  name: contact_point
  description: steady contact force for probe tips ahead, above, below and beside the centre of mass; 5 seeds
  base: contact_base.yaml
  combine: zip
  parameters:
    - key: vehicle.probe_B_m
      label: probe
      values: [[0.3, 0, 0], [0.5, 0, 0], [0.4, 0, 0.1], [0.4, 0, -0.1], [0.4, 0.02, 0], [0.3, 0, 0.1]]
    - key: controller.vehicle
      label: contact
      values:
        - {contact_x: 0.3, contact_y: 0.0, contact_z: 0.0}
        - {contact_x: 0.5, contact_y: 0.0, contact_z: 0.0}
        - {contact_x: 0.4, contact_y: 0.0, contact_z: 0.1}
        - {contact_x: 0.4, contact_y: 0.0, contact_z: -0.1}
        - {contact_x: 0.4, contact_y: 0.02, contact_z: 0.0}
        - {contact_x: 0.3, contact_y: 0.0, contact_z: 0.1}
    - key: ground_station[0].p_ref_W_m[0]
      label: hold
      values: [0.60, 0.40, 0.50, 0.50, 0.50, 0.60]
    - key: initial.p_WB_W_m[0]
      label: start
      values: [0.60, 0.40, 0.50, 0.50, 0.50, 0.60]
  set:
    ground_station[1].f_v_W_N[0]: 2.0
  seeds: {count: 5, start: 1}
  checks:
    - name: the same steady force wherever the probe is
      metric: steady contact force
      scales_as: {}
      tol: 0.02   # a ratio of two runs, each within 1% of the closed form
  plot:
    axis: x
    force: ft0_fz_N
