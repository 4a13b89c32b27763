# error: faults[0].sensor.device: no wall has an F/T sensor
name: x
duration_s: 5
walls:
  - name: floor
    point_W_m: [0, 0, 0]
    normal_W: [0, 0, -1]
faults:
  - at_s: 1
    sensor: {device: wall_ft, mode: stuck}
