# error: 54_duration_zero_at_its_key.yaml:3:13: duration_s: a scenario needs a duration > 0, got 0.0
name: x
duration_s: 0.0
