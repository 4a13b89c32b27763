# error: harness.stall: unknown key
name: x
duration_s: 5
harness:
  stall: 3
