# error: ground_station[0]
name: x
duration_s: 5
ground_station:
  - t_s: 7
    arm: true
