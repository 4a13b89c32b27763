# bus_off.yaml — the plant's vehicle-bus endpoint (the IMU, mocap, ESC and ground-station nodes)
# goes bus-off for 300 ms in hover: the controller hears nothing and the ESCs get nothing.
#
# Set-up. hover.yaml's take-off to (0, 0, -1) m; from t = 6.0 s to 6.3 s the plant's endpoint on the
# private simbus is bus-off (simbus_set_bus_off: the bus refuses its frames and gives it none, and
# tells the other endpoints with a bus-off error frame, then a restarted one).
#
# Expected. With no frame at all the controller's watchdog (driven by mocap poses) cannot run, and
# the ESCs see no command: they stop the motors after esc.timeout_s = 0.2 s (0.2 s after the last
# command, measured from the fault). When the endpoint restarts at 6.3 s, the first frames carry a
# pose captured at 6.29 s (10 ms mocap latency) ahead of the boundary's IMU sample: the watchdog
# sees the pose 292 ms after the last sample and disarms (imu_silence), stamped with the pose's
# capture time, 0.29 s after the fault (the bounds: [0.28, 0.302] s, the bus-off time + one IMU
# period at most). The vehicle has fallen meanwhile. The recorder sees the two error frames.
name: bus_off
description: the plant's vehicle endpoint is bus-off for 300 ms in hover; ESC timeout, then imu_silence => disarm
duration_s: 9
seed: 90

vehicle:
  extra_contact_points_B_m: [[0.15, 0.15, 0.10], [0.15, -0.15, 0.10], [-0.15, 0.15, 0.10], [-0.15, -0.15, 0.10]]

initial:
  p_WB_W_m: [0.0, 0.0, -0.1]

walls:
  - name: floor
    point_W_m: [0.0, 0.0, 0.0]
    normal_W: [0.0, 0.0, -1.0]

ground_station:
  - t_s: 0.5
    arm: true
    mode: hold
    p_ref_W_m: [0.0, 0.0, -1.0]
    yaw_rad: 0.0

faults:
  - at_s: 6.0
    until_s: 6.3
    bus_off: {bus: vehicle}

expect:
  - name: hovering before the fault
    metric: position_error
    window_s: [4, 6]
    max: 0.02
  - name: the ESCs stop the motors after their 0.2 s timeout
    metric: motors_off_delay
    min: 0.19
    max: 0.21
  - name: imu_silence (disarm) at the first sample after the restart
    metric: failsafe_delay
    reason: imu_silence
    action: disarm
    min: 0.28
    max: 0.302
  - name: disarmed then
    metric: disarm_delay
    max: 0.302
  - name: the recorder saw the bus-off and restart error frames
    counter: bus.error_frames
    equals: 2
  - name: "the adapter held back every frame of the 300 ms: IMU 150 x 3, mocap 30 x 4, ESC Status 24 x 3, ground station 3 x 4, NodeStatus 7"
    counter: plant.faults.entries.0.frames
    equals: 661
