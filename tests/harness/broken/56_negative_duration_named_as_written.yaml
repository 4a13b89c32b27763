# error: 56_negative_duration_named_as_written.yaml:3:13: duration_s: must be >= 0
name: x
duration_s: -2
