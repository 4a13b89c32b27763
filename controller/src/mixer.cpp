#include "hil/control/mixer.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace hil::control {

Mixer::Mixer(const RotorParams& p) : p_(p) {
  auto fail = [](const std::string& what) { throw std::invalid_argument("rotor: " + what); };
  for (size_t i = 0; i < 4; ++i) {
    if (!std::isfinite(p.x_m[i]) || !std::isfinite(p.y_m[i]))
      fail("position of rotor " + std::to_string(i) + " not finite");
    if (p.spin[i] != 1 && p.spin[i] != -1) fail("spin of rotor " + std::to_string(i) + " must be +1 or -1");
  }
  if (!(std::isfinite(p.k_f) && p.k_f > 0)) fail("k_f must be > 0");
  if (!(std::isfinite(p.k_m) && p.k_m > 0)) fail("k_m must be > 0");
  if (!(std::isfinite(p.omega_max_rad_s) && p.omega_max_rad_s > 0)) fail("omega_max must be > 0");
  if (!(std::isfinite(p.omega_min_armed_rad_s) && p.omega_min_armed_rad_s >= 0 &&
        p.omega_min_armed_rad_s < p.omega_max_rad_s))
    fail("omega_min_armed must be in [0, omega_max)");
  for (int i = 0; i < 4; ++i) {
    const auto s = static_cast<size_t>(i);
    T_M_(0, i) = 1.0;
    T_M_(1, i) = -p.y_m[s];
    T_M_(2, i) = p.x_m[s];
    T_M_(3, i) = p.spin[s] * p.k_m / p.k_f;
  }
  const double det = T_M_.determinant();
  if (!(std::abs(det) > 1e-12)) fail("layout gives a singular T_M (eq. 12): check positions and spins");
  T_M_inv_ = T_M_.inverse();
  const double share = T_M_inv_(0, 0);
  for (int i = 1; i < 4; ++i)
    if (std::abs(T_M_inv_(i, 0) - share) > 1e-9 * std::abs(share))
      fail("layout must give every rotor an equal share of collective thrust (symmetric layout)");
  f_min_ = p.k_f * p.omega_min_armed_rad_s * p.omega_min_armed_rad_s;
  f_max_ = p.k_f * p.omega_max_rad_s * p.omega_max_rad_s;
}

MixerOutput Mixer::mix(double thrust_N, const Vec3& M_B) const {
  MixerOutput out;
  const double lo = f_min_, hi = f_max_;
  // 1. roll/pitch differential
  Vec4 d = T_M_inv_.col(1) * M_B.x() + T_M_inv_.col(2) * M_B.y();
  const double spread = d.maxCoeff() - d.minCoeff();
  if (spread > hi - lo) {
    d *= (hi - lo) / spread;
    out.flags |= mixer_flags::kRollPitchScaled;
  }
  // 2. collective: every rotor carries the same share, so shifting the collective is a uniform add.
  Vec4 f = T_M_inv_.col(0) * thrust_N + d;
  if (f.maxCoeff() > hi) {
    f.array() -= f.maxCoeff() - hi;
    out.flags |= mixer_flags::kCollectiveReduced;
  }
  if (f.minCoeff() < lo) {
    f.array() += lo - f.minCoeff();
    out.flags |= mixer_flags::kCollectiveRaised;
  }
  // 3. yaw: the largest fraction that fits.
  const Vec4 e = T_M_inv_.col(3) * M_B.z();
  double alpha = 1.0;
  for (int i = 0; i < 4; ++i) {
    if (e[i] > 0) alpha = std::min(alpha, (hi - f[i]) / e[i]);
    if (e[i] < 0) alpha = std::min(alpha, (lo - f[i]) / e[i]);
  }
  alpha = std::max(alpha, 0.0);
  if (alpha < 1.0) out.flags |= mixer_flags::kYawReduced;
  f += alpha * e;
  out.rotor_thrust_N = f.cwiseMax(lo).cwiseMin(hi);  // removes rounding below 1 ulp
  out.wrench_achieved = T_M_ * out.rotor_thrust_N;
  return out;
}

int16_t Mixer::esc_command(double f) const {
  if (!(f > 0.0)) return 0;  // also catches NaN
  const double omega = std::sqrt(f / p_.k_f);
  const double cmd = std::round(kEscCommandMax * omega / p_.omega_max_rad_s);
  return static_cast<int16_t>(std::clamp(cmd, 0.0, static_cast<double>(kEscCommandMax)));
}

double Mixer::speed_of_command(int cmd) const {
  if (cmd <= 0) return 0.0;
  return p_.omega_max_rad_s * std::min(cmd, kEscCommandMax) / kEscCommandMax;
}

}  // namespace hil::control
