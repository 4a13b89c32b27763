# error: controller.imp.z.kd: expected a number
name: x
duration_s: 5
controller:
  imp:
    z: {kd: [1, 2]}
