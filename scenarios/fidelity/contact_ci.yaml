# contact_ci.yaml — the contact-fidelity sweep of CI: nine representative corners of the full grids
# (contact_force.yaml, contact_gain_ratio.yaml, contact_wall.yaml, contact_point.yaml), five seeds
# each, on contact_base.yaml (the probe pressed on a wall, 30 s of steady contact judged against
# the closed form (K_p^r/K_p^v)|f_v|: within 1% on the mean, the force estimate within 3% RMS).
#
#   f_v       0.25 N and 4 N at K_p^r = K_p^v (the smallest force and near the capacity, 4.24 N)
#   K_p^v     57.6 and 3.6 N/m at f_v = 1 N: K_p^r/K_p^v = 0.25 and 4 (0.25 N and 4 N)
#   wall      k = 2e3 and 5e4 N/m (the documented range's ends), and the plate 1 m further away
#   probe     (0.3, 0, 0.1) and (0.5, 0, -0.1) m: shorter and below, longer and above the centre
#             of mass (the controller told the same, vehicle.contact_*)
#
# Across runs: the steady force scales as f_v / K_p^v (the closed form; the wall and the probe do
# not enter it) within 2% (a ratio of two runs, each within 1%): |(F_i/F_0) / ((f_v,i/f_v,0) (K_p^v,0/K_p^v,i)) − 1| <= 0.02.
#
# hil sweep scenarios/fidelity/contact_ci.yaml --out runs/contact_ci --jobs 2
sweep:
  name: contact_ci
  description: contact fidelity, CI subset — f_v, K_p^r/K_p^v, wall stiffness and position, probe offsets; 5 seeds
  base: contact_base.yaml
  combine: zip
  parameters:
    - key: ground_station[1].f_v_W_N[0]
      label: fv
      values: [0.25, 4.0, 1.0, 1.0, 2.0, 2.0, 2.0, 2.0, 2.0]
    - key: controller.vm.x.stiffness
      label: kpv
      values: [14.4, 14.4, 57.6, 3.6, 14.4, 14.4, 14.4, 14.4, 14.4]
    - key: walls[1].stiffness_N_per_m
      label: k
      values: [1.0e4, 1.0e4, 1.0e4, 1.0e4, 2.0e3, 5.0e4, 1.0e4, 1.0e4, 1.0e4]
    - key: walls[1].point_W_m
      label: wall
      values: [[0.95, 0, 0], [0.95, 0, 0], [0.95, 0, 0], [0.95, 0, 0], [0.95, 0, 0], [0.95, 0, 0], [1.95, 0, 0], [0.95, 0, 0], [0.95, 0, 0]]
    - key: vehicle.probe_B_m
      label: probe
      values: [[0.4, 0, 0], [0.4, 0, 0], [0.4, 0, 0], [0.4, 0, 0], [0.4, 0, 0], [0.4, 0, 0], [0.4, 0, 0], [0.3, 0, 0.1], [0.5, 0, -0.1]]
    - key: controller.vehicle
      label: contact
      values:
        - {contact_x: 0.4, contact_z: 0.0}
        - {contact_x: 0.4, contact_z: 0.0}
        - {contact_x: 0.4, contact_z: 0.0}
        - {contact_x: 0.4, contact_z: 0.0}
        - {contact_x: 0.4, contact_z: 0.0}
        - {contact_x: 0.4, contact_z: 0.0}
        - {contact_x: 0.4, contact_z: 0.0}
        - {contact_x: 0.3, contact_z: 0.1}
        - {contact_x: 0.5, contact_z: -0.1}
    - key: ground_station[0].p_ref_W_m[0]
      label: hold
      values: [0.50, 0.50, 0.50, 0.50, 0.50, 0.50, 1.50, 0.60, 0.40]
    - key: initial.p_WB_W_m[0]
      label: start
      values: [0.50, 0.50, 0.50, 0.50, 0.50, 0.50, 1.50, 0.60, 0.40]
  seeds: {count: 5, start: 1}
  checks:
    - name: steady forces scale as the closed form f_v / K_p^v (K_p^r = 14.4 N/m)
      metric: steady contact force
      scales_as: {fv: 1, kpv: -1}
      tol: 0.02   # a ratio of two runs, each within 1% of the closed form
  plot:
    axis: x
    force: ft0_fz_N
