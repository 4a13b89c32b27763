# bus_flood.yaml — a babbling node loads the vehicle bus in hover, with simbus modelling the bit
# rate: the flood delays every frame behind it, control gets later, the hover holds.
#
# Set-up. hover.yaml's take-off to (0, 0, -1) m on a vehicle bus that models a 1 Mbit/s wire
# (buses.bitrate: frames are stamped with the end of their transmission, queued first-in first-out;
# the plant applies a command from its stamp). From t = 6 s to 9 s node 99 sends 8-byte frames of
# a type nobody consumes at 2500 Hz and priority 0: 2500 x 160 bits = 400 kbit/s on top of the
# default schedule's 465 kbit/s (hil bus-load), 86% of the wire.
#
# Expected. Without the flood a command's bus stamp is about 0.7 ms after its sample (the
# boundary's frames, the sample's 3 frames, the controller's reply: the median of the report's
# stamp_latency_us), so it acts at the next step as without the model; with the flood the frames
# queue behind it (a FIFO wire: the model's worst case, a priority-0 flood), the latency grows to a
# few ms (measured max 6.2 ms) but stays bounded because the load is under 100%, and the hover
# holds within 2 cm. A flood beyond 100% of the wire would grow the queue without
# bound: the controller has no failsafe for a late bus (docs/faults.md).
name: bus_flood
description: a 400 kbit/s babbling node on a modelled 1 Mbit/s bus in hover; later commands, hover holds
duration_s: 11
seed: 89

buses:
  bitrate: 1000000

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
    until_s: 9.0
    flood: {node: 99, rate_hz: 2500, priority: 0}

expect:
  - name: hovering before the flood
    metric: position_error
    window_s: [4, 6]
    max: 0.02
  - name: the hover holds through the flood
    metric: position_error
    window_s: [6, 11]
    max: 0.02
  - name: the flood went out (2500 Hz over the boundaries 6.000 .. 8.999 s, floor(2999 x 2.5) + 1 frames)
    counter: plant.faults.entries.0.applied
    equals: 7498
  - name: frames queued behind others on the modelled wire
    counter: plant.medium_frames_delayed
    min: 7500
  - name: the flood made commands later (worst sample-to-command latency above 2 ms)
    counter: plant.stamp_latency_us.max
    min: 2000
  - name: but bounded (under 10 ms)
    counter: plant.stamp_latency_us.max
    max: 10000
