faults:
  - at_s: 4.0
    until_s: 10.0
    frames: {message: mocap, action: corrupt, mode: bit_flip, bits: 3, every: 7}
  - at_s: 4.0
    until_s: 10.0
    frames: {message: imu, action: corrupt, mode: tail, every: 50}
  - at_s: 4.0
    until_s: 10.0
    frames: {message: esc_status, action: corrupt, mode: dlc, every: 5}
  - at_s: 4.0
    until_s: 10.0
    frames: {message: mocap, action: duplicate, every: 11}
  - at_s: 4.0
    until_s: 10.0
    frames: {message: mocap, action: reorder, every: 13}
  - at_s: 4.0
    until_s: 10.0
    frames: {message: raw_command, direction: rx, action: corrupt, mode: tail, every: 100}
  - at_s: 4.0
    until_s: 10.0
    frames: {message: raw_command, direction: rx, action: duplicate, probability: 0.02}
  - at_s: 4.0
    until_s: 10.0
    foreign_command: {node: 41, rate_hz: 10, arm: false, mode: land}

