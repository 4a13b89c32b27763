# error: 46_empty_value_at_its_key.yaml:3:1: duration_s: expected a number
name: x
duration_s:

walls: []
