# error: 5:3: harness.stall_timeout: unknown key (did you mean 'stall_timeout_s'?; known here:
name: x
duration_s: 5
harness:
  stall_timeout: 2
