# A vehicle resting on the floor, disarmed, for the preflight and gcs tests: no scripted commands
# (the tests bring their own ground station or none), default sensors and ESCs.
seed: 1
vehicle:
  extra_contact_points_B_m: [[0.15, 0.15, 0.10], [0.15, -0.15, 0.10], [-0.15, 0.15, 0.10], [-0.15, -0.15, 0.10]]
initial:
  p_WB_W_m: [0.0, 0.0, -0.1]
walls:
  - name: floor
    point_W_m: [0.0, 0.0, 0.0]
    normal_W: [0.0, 0.0, -1.0]
