# error: faults[0].at_s: must be in [0, 5], got 7
name: x
duration_s: 5
faults:
  - at_s: 7
    motor: {index: 0}
