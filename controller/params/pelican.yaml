# Controller parameters for an AscTec-Pelican-class quadrotor. `hil-controller --print-params` lists
# every key with its unit, default, range and meaning, and the authority derived from them; keys left
# out keep their defaults; unknown keys are errors. The file holds exactly the defaults.
#
# The vehicle numbers are the shared vehicle preset (bus/preset/include/hil/preset/vehicle.hpp, which
# names their sources; the plant uses the same ones, and tests/controller/test_params.cpp checks this
# file against it):
# - mass 1.6 kg, inertia diag(0.016, 0.016, 0.032) kg*m^2, gravity 9.80665 m/s^2;
# - "+" layout, arm length 0.21 m: rotor 0 at (+L, 0), 1 at (0, +L), 2 at (-L, 0), 3 at (0, -L) in
#   body FRD; reaction torque on the airframe about +z_B is +s_i k_m w_i^2 with s = (+1, -1, +1, -1);
# - k_f = 8.54858e-6 N/(rad/s)^2 and k_m = 0.016 k_f;
# - omega_max = 838 rad/s; ESC i = rotor i = RawCommand cmd[i] = node 20 + i; target speed
#   w = omega_max * cmd / 8191. Motor time constants (0.0125 s up, 0.025 s down) are the plant's;
# - the contact probe F_e at (0.40, 0, 0) m in body FRD.
# Gains: position loops at about 3 rad/s (x, y) and 4 rad/s (z), critically damped for 1.6 kg; the
# virtual mass equal to the vehicle (m_v/m = 1, K_p^r/K_p^v = 1, so a steady contact force equals f_v).

vehicle:
  mass: 1.6              # kg
  inertia_xx: 0.016      # kg*m^2
  inertia_yy: 0.016
  inertia_zz: 0.032
  gravity: 9.80665       # m/s^2
  contact_x: 0.4         # m, the contact point F_e in body FRD (its moment sets the authority)
  contact_y: 0.0
  contact_z: 0.0

rotor:
  r0: {x: 0.21, y: 0.0, spin: 1}     # m, m, sign
  r1: {x: 0.0, y: 0.21, spin: -1}
  r2: {x: -0.21, y: 0.0, spin: 1}
  r3: {x: 0.0, y: -0.21, spin: -1}
  k_f: 8.54858e-6        # N/(rad/s)^2
  k_m: 1.3677728e-7      # N*m/(rad/s)^2 = 0.016 * k_f
  omega_max: 838.0       # rad/s at command 8191
  omega_min_armed: 100.0 # rad/s idle while armed

est:
  att_gain: 2.0          # 1/s
  gyro_bias_gain: 0.5    # 1/s^2
  pos_bandwidth: 8.0     # rad/s
  accel_bias_bandwidth: 0.5  # rad/s: the acceleration bias (a tilt error of the estimate, g x 1e-4 rad)
  mocap_period: 0.01     # s (100 Hz)
  mocap_max_age: 0.2     # s
  imu_period: 0.002      # s (500 Hz)
  max_imu_dt: 0.05       # s

vm:
  coupling: quadrotor    # eq. 20
  x: {mass: 1.6, stiffness: 14.4, damping_abs: 9.6, damping_rel: 0.0, anchor: 0.0}
  y: {mass: 1.6, stiffness: 14.4, damping_abs: 9.6, damping_rel: 0.0, anchor: 0.0}
  z: {mass: 1.6, stiffness: 25.6, damping_abs: 12.8, damping_rel: 0.0, anchor: 25.6}
  f_v_max: 5.0           # N per axis

imp:
  x: {kp: 14.4, kd: 9.6}   # N/m, N*s/m
  y: {kp: 14.4, kd: 9.6}
  z: {kp: 25.6, kd: 12.8}

att:
  omega_n_roll_pitch: 20.0   # rad/s
  omega_n_yaw: 8.0          # its stiffness J w^2 holds the probe against yaw buckling (authority)
  zeta: 0.8
  integral_gain: 4.0         # 1/s, k_i (< 2 zeta omega_n = 12.8 for yaw)
  integral_limit: 0.0        # N*m per axis; 0 = derived: the rotors' moment authority at hover

thrust:
  tilt_max: 0.6          # rad
  min: 0.5               # N
  max_fraction: 0.9      # of 4 k_f omega_max^2 = 24.0 N
  singular: 0.01         # N

fo:
  tau: 0.05              # s

fl:
  max_force: 0.0         # N, 0 = the vehicle's contact-force capacity (refused above it)
  tau: 0.5               # s

fs:
  imu_timeout: 0.05      # s  => disarm
  mocap_timeout: 0.1     # s  => land
  esc_timeout: 0.25      # s  => land
  node_status_timeout: 3.0  # s => hold
  imu_stuck_time: 0.1    # s  bit-identical IMU samples => disarm (0 = off)
  mocap_stuck_time: 0.1  # s  bit-identical poses => land (0 = off)
  rotor_lost_time: 0.1   # s  an ESC's speed below rotor_lost_ratio of its command => disarm (0 = off)
  rotor_lost_ratio: 0.5
  clear_time: 1.0        # s

hold:
  max_speed: 0.5         # m/s
  max_yaw_rate: 1.0      # rad/s

land:
  speed: 0.4             # m/s
  detect_speed: 0.1      # m/s
  detect_error: 0.3      # m
  detect_time: 1.0       # s
  timeout: 60.0          # s

nodes:
  ground_station: 40
  imu: 30
  mocap: 31
  esc_base: 20
  require_node_status: 1
