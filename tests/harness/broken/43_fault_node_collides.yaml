# error: faults[0]: node 20 is already a node of the run
name: x
duration_s: 5
faults:
  - at_s: 1
    until_s: 2
    flood: {node: 20, rate_hz: 100, priority: 0}
