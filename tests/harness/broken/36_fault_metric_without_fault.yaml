# error: metric disarm_delay is measured from fault 0, but the scenario has 0 fault(s)
name: x
duration_s: 5
expect:
  - metric: disarm_delay
    max: 1
