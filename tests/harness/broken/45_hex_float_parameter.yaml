# error: 45_hex_float_parameter.yaml:6:11: controller.att.zeta: expected a number, got '0x1p1' (decimal numbers only)
name: x
duration_s: 5
controller:
  att:
    zeta: 0x1p1
