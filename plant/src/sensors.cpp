#include "sensors.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "model.hpp"

namespace hil::plant::detail {

double saturate_quantise(double x, double range, double resolution) {
  double y = std::clamp(x, -range, range);
  if (resolution > 0.0) y = resolution * std::nearbyint(y / resolution);
  return y;
}

FtSensorModel::FtSensorModel(const FtSensorParams& p, int64_t dt_us)
    : p_(p), period_us_(period_us_for(p.rate_hz, dt_us, "rate_hz")) {
  const double h = static_cast<double>(dt_us) * 1e-6;
  alpha_ = p.bandwidth_hz > 0.0 ? 1.0 - std::exp(-2.0 * std::numbers::pi * p.bandwidth_hz * h) : 1.0;
}

void FtSensorModel::advance(const Vec6& wrench_prev) {
  y_ += alpha_ * (wrench_prev - y_);
}

WrenchSample FtSensorModel::read(int64_t t_us, NoiseSource& noise) const {
  WrenchSample s;
  s.t_us = t_us;
  for (int j = 0; j < 6; ++j) {
    const double x = y_[j] + p_.bias[j] + p_.noise_std[j] * noise.normal();
    const double v = saturate_quantise(x, p_.range[j], p_.resolution[j]);
    if (j < 3) {
      s.force_N[j] = v;
    } else {
      s.torque_N_m[j - 3] = v;
    }
  }
  return s;
}

ImuModel::ImuModel(const ImuParams& p, int64_t dt_us)
    : p_(p), period_us_(period_us_for(p.rate_hz, dt_us, "imu.rate_hz")) {
  const double root_rate = std::sqrt(p.rate_hz);
  gyro_sigma_ = p.gyro_noise_density * root_rate;
  accel_sigma_ = p.accel_noise_density * root_rate;
}

ImuSample ImuModel::read(int64_t t_us, const Vec3& w_B, const Vec3& f_B, NoiseSource& noise) const {
  ImuSample s;
  s.t_us = t_us;
  for (int j = 0; j < 3; ++j) {
    s.gyro_B_rad_s[j] = std::clamp(w_B[j] + p_.gyro_bias_rad_s[j] + gyro_sigma_ * noise.normal(),
                                   -p_.gyro_range_rad_s, p_.gyro_range_rad_s);
  }
  for (int j = 0; j < 3; ++j) {
    s.accel_B_m_s2[j] = std::clamp(f_B[j] + p_.accel_bias_m_s2[j] + accel_sigma_ * noise.normal(),
                                   -p_.accel_range_m_s2, p_.accel_range_m_s2);
  }
  return s;
}

MocapModel::MocapModel(const MocapParams& p, int64_t dt_us)
    : p_(p), period_us_(period_us_for(p.rate_hz, dt_us, "mocap.rate_hz")) {
  latency_us_ = (p.latency_us + dt_us - 1) / dt_us * dt_us;
  // Poses in flight at once: one per period within the latency, plus the one measured now.
  ring_.resize(static_cast<size_t>(latency_us_ / period_us_ + 2));
}

bool MocapModel::step(int64_t t_us, const Vec3& p_W, const Eigen::Quaterniond& q_WB, NoiseSource& noise,
                      MocapSample* out) {
  if (due_at(t_us, period_us_)) {
    MocapSample m;
    m.t_measured_us = t_us;
    m.t_delivered_us = t_us + latency_us_;
    for (int j = 0; j < 3; ++j) m.p_WB_W_m[j] = p_W[j] + p_.position_noise_m * noise.normal();
    Vec3 dtheta;
    for (int j = 0; j < 3; ++j) dtheta[j] = p_.attitude_noise_rad * noise.normal();
    m.q_WB = (q_WB * quat_exp(dtheta)).normalized();
    // The ring is sized so it never overflows; the oldest entry would be overwritten otherwise.
    ring_[(head_ + count_) % ring_.size()] = m;
    if (count_ < ring_.size()) {
      ++count_;
    } else {
      head_ = (head_ + 1) % ring_.size();
    }
  }
  if (count_ > 0 && ring_[head_].t_delivered_us <= t_us) {
    *out = ring_[head_];
    head_ = (head_ + 1) % ring_.size();
    --count_;
    return true;
  }
  return false;
}

}  // namespace hil::plant::detail
