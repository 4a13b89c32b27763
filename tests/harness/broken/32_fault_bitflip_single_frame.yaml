# error: faults[0].frames.mode: raw_command is a single-frame transfer without a CRC
name: x
duration_s: 5
faults:
  - at_s: 1
    frames: {message: raw_command, action: corrupt, mode: bit_flip}
