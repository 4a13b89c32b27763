name: anchors
duration_s: &d 3
seed: 5
physics: {dt_us: 1000}
walls:
  - name: plate
    point_W_m: &p [0.95, 0.0, 0.0]
    normal_W: [-1.0, 0.0, 0.0]
    ft_sensor: {rate_hz: 500}
pushes:
  - profile: csv
    csv: push.csv
    start_s: 1
    direction: [1, 0, 0]
  - profile: csv
    csv: push3.csv
    start_s: 2
ground_station:
  - t_s: 0.5
    arm: true
    mode: hold
    p_ref_W_m: [0, 0, -1]
  - t_s: 1
    mode: interaction
    f_v_W_N: *p
expect:
  - metric: position_error
    window_s: [0, *d]
    max: 1
