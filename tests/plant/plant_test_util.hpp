// Helpers shared by the plant tests: worlds with the parts a test does not look at switched off.
#pragma once

#include <cmath>
#include <numbers>

#include "hil/plant/plant.hpp"

namespace hil::plant::test {

// Every sensor noiseless and unbiased, quantisation off.
inline void silence_sensors(World& w) {
  w.imu.gyro_noise_density = 0.0;
  w.imu.accel_noise_density = 0.0;
  w.mocap.position_noise_m = 0.0;
  w.mocap.attitude_noise_rad = 0.0;
  for (WallParams& wall : w.walls) {
    if (wall.ft_sensor) {
      wall.ft_sensor->noise_std.setZero();
      wall.ft_sensor->resolution.setZero();
    }
  }
  if (w.hand_ft) {
    w.hand_ft->sensor.noise_std.setZero();
    w.hand_ft->sensor.resolution.setZero();
  }
}

// A vehicle with no aerodynamic drag, sensors silent, ESC timeout off.
inline World quiet_world() {
  World w;
  w.vehicle.drag_linear_N_s_m.setZero();
  w.vehicle.drag_quadratic_N_s2_m2.setZero();
  w.vehicle.drag_angular_N_m_s.setZero();
  w.esc.timeout_us = 0;
  silence_sensors(w);
  return w;
}

inline void run_steps(Plant& p, int n) {
  for (int i = 0; i < n; ++i) {
    if (p.step() != StepStatus::kOk) return;
  }
}

}  // namespace hil::plant::test
