# error: controller.vm.x.mass: must be in
name: x
duration_s: 5
controller:
  vm:
    x: {mass: 0}
