# error: ground_station[1]
name: x
duration_s: 5
ground_station:
  - t_s: 2
    arm: true
  - t_s: 1
    mode: hold
