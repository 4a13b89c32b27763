// Attitude control: geometric PD on SO(3) (Lee, Leok, McClamroch 2010), the high-gain inner loop
// that the paper's cascade assumes (section IV-B: the attitude loop compensates M_ext so that eq. 14
// holds).
//
// Law (R = R_WB from the estimate, R_d = R_WB_des from eq. 16, ω = body rate in B, ω_d = 0):
//   e_R = ½ vee(R_dᵀ R − Rᵀ R_d),   e_ω = ω − Rᵀ R_d ω_d = ω
//   M_B = −K_R e_R − K_ω e_ω + ω × J ω                                     [N·m, body FRD]
// with diagonal gains set from a natural frequency and damping ratio per axis on the linearised
// J ė_ω = −K_R e_R − K_ω e_ω: K_R = J ω_n², K_ω = 2 ζ ω_n J. e_R is the sine-like SO(3) error; it is
// continuous everywhere and the law is almost-globally stable (the equilibrium 180° away is unstable).
#pragma once

#include "hil/control/types.hpp"

namespace hil::control {

struct AttitudeControlParams {
  Vec3 inertia_kg_m2 = Vec3(0.016, 0.016, 0.032);  ///< J = diag, body FRD, > 0
  double omega_n_roll_pitch_rad_s = 20.0;          ///< > 0
  double omega_n_yaw_rad_s = 6.0;                  ///< > 0
  double zeta = 0.8;                               ///< > 0
};

class AttitudeControl {
 public:
  /// Throws std::invalid_argument naming the field.
  explicit AttitudeControl(const AttitudeControlParams& params);

  /// Body moments M_B [N·m] for the attitude q_WB, body rate omega_B [rad/s] and setpoint q_WB_des.
  Vec3 moments(const Quat& q_WB, const Vec3& omega_B, const Quat& q_WB_des) const;

  /// The SO(3) error e_R (exposed for tests).
  static Vec3 attitude_error(const Mat3& R, const Mat3& R_d);

  const Vec3& k_R() const { return k_R_; }
  const Vec3& k_omega() const { return k_omega_; }

 private:
  Vec3 inertia_;
  Vec3 k_R_;
  Vec3 k_omega_;
};

}  // namespace hil::control
