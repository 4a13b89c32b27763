# hover_realtime.yaml — the hover of hover.yaml in real time: the plant paces its physics steps to
# the wall clock (CLOCK_MONOTONIC deadlines), never waits for the controller, and records every
# command's sensor-to-command latency and every deadline it missed.
#
# What it shows: the same controller binary flies when nothing waits for it, as on the vehicle.
# The run takes its duration in wall time (8 s).
#
# Bounds: hover within 2 cm RMS after the climb (twice the lockstep bound: commands now arrive a
# variable fraction of a step late). Latency: the median command latency under 1 ms (the controller's
# cycle costs a few microseconds, and a sample's command is due before the next physics step), and
# fewer than 10% of the 4000 IMU samples left unanswered before the next one — loose bounds, because
# this runs on shared CI machines without real-time priority; the figures are in result.json
# (reports.hil-plant.realtime) and in the summary.
name: hover_realtime
description: take off and hover in real time; reports command latency and deadline misses
mode: realtime
duration_s: 8
seed: 2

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

expect:
  - metric: position_error
    window_s: [5, 8]
    max: 0.02
  - name: median command latency under 1 ms
    counter: plant.realtime.command_latency_us.median
    max: 1000
  - name: under 10% of samples unanswered
    counter: plant.samples_unanswered
    max: 400
