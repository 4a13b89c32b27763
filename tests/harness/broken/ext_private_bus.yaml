# error: harness.controller: an external controller needs a named vehicle bus
name: x
duration_s: 5
harness:
  controller: external
