# error: 42_attitude_integral_rule.yaml:7:5: controller.att.integral_gain: parameter 'att.integral_gain' must be below 2 'att.zeta'
name: x
duration_s: 5
controller:
  att:
    zeta: 0.5
    integral_gain: 10
