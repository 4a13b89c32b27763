# error: controller.imp.x.kpp: unknown controller parameter
name: x
duration_s: 5
controller:
  imp:
    x: {kpp: 3}
