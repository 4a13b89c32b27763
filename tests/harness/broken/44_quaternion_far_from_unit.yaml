# error: 44_quaternion_far_from_unit.yaml:5:14: initial.q_WB_wxyz: must be a unit quaternion
name: x
duration_s: 5
initial:
  q_WB_wxyz: [1e200, 1e200, 0, 0]
