#include "hil/control/attitude_control.hpp"

#include <cmath>
#include <stdexcept>

namespace hil::control {

AttitudeControl::AttitudeControl(const AttitudeControlParams& p) : inertia_(p.inertia_kg_m2) {
  if (!(all_finite(p.inertia_kg_m2) && p.inertia_kg_m2.minCoeff() > 0))
    throw std::invalid_argument("attitude: inertia_kg_m2 must be finite and > 0");
  if (!(std::isfinite(p.omega_n_roll_pitch_rad_s) && p.omega_n_roll_pitch_rad_s > 0))
    throw std::invalid_argument("attitude: omega_n_roll_pitch_rad_s must be > 0");
  if (!(std::isfinite(p.omega_n_yaw_rad_s) && p.omega_n_yaw_rad_s > 0))
    throw std::invalid_argument("attitude: omega_n_yaw_rad_s must be > 0");
  if (!(std::isfinite(p.zeta) && p.zeta > 0)) throw std::invalid_argument("attitude: zeta must be > 0");
  const Vec3 wn(p.omega_n_roll_pitch_rad_s, p.omega_n_roll_pitch_rad_s, p.omega_n_yaw_rad_s);
  k_R_ = inertia_.cwiseProduct(wn.cwiseProduct(wn));
  k_omega_ = 2.0 * p.zeta * inertia_.cwiseProduct(wn);
  if (!(std::isfinite(p.integral_gain_1_s) && p.integral_gain_1_s >= 0))
    throw std::invalid_argument("attitude: integral_gain_1_s must be >= 0");
  if (!(p.integral_gain_1_s < 2.0 * p.zeta * std::min(p.omega_n_roll_pitch_rad_s, p.omega_n_yaw_rad_s)))
    throw std::invalid_argument(
        "attitude: integral_gain_1_s must be below 2 zeta omega_n (Routh) on every axis");
  if (!(all_finite(p.integral_limit_N_m) && p.integral_limit_N_m.minCoeff() >= 0))
    throw std::invalid_argument("attitude: integral_limit_N_m must be >= 0 on every axis");
  k_i_ = p.integral_gain_1_s;
  m_i_max_ = p.integral_limit_N_m;
}

Vec3 AttitudeControl::attitude_error(const Mat3& R, const Mat3& R_d) {
  const Mat3 e = 0.5 * (R_d.transpose() * R - R.transpose() * R_d);  // skew-symmetric
  return {e(2, 1), e(0, 2), e(1, 0)};                                // vee
}

Vec3 AttitudeControl::moments(const Quat& q_WB, const Vec3& omega_B, const Quat& q_WB_des, double dt,
                              bool integrate) {
  const Mat3 R = q_WB.toRotationMatrix();
  const Mat3 R_d = q_WB_des.toRotationMatrix();
  const Vec3 e_R = attitude_error(R, R_d);
  if (integrate && dt > 0 && all_finite(e_R)) {
    m_i_ -= (k_i_ * dt) * k_R_.cwiseProduct(e_R);
    m_i_ = m_i_.cwiseMax(-m_i_max_).cwiseMin(m_i_max_);
  }
  const Vec3 J_omega = inertia_.cwiseProduct(omega_B);
  return -k_R_.cwiseProduct(e_R) - k_omega_.cwiseProduct(omega_B) + m_i_ + omega_B.cross(J_omega);
}

}  // namespace hil::control
