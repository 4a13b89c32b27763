# error: 48_controller_node_mismatch.yaml:6:5: controller.nodes.imu: parameter 'nodes.imu' is 33, but the run's IMU is node 30
name: x
duration_s: 5
controller:
  nodes:
    imu: 33
