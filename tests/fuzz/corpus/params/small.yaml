vehicle: {mass: 1.2}
fs:
  imu_timeout: 0.02
imp:
  x: {kp: 3}
