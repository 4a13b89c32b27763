# error: harness.expect_end: must be one of
name: x
duration_s: 5
harness:
  expect_end: exploded
