# error: buses.bitrate: the medium model is simbus's
name: x
duration_s: 5
buses:
  vehicle: vcan0
  bitrate: 1000000
