// Attitude control: geometric PD on SO(3) (Lee, Leok, McClamroch 2010), the high-gain inner loop
// that the paper's cascade assumes (section IV-B: the attitude loop compensates M_ext so that eq. 14
// holds).
//
// Law (R = R_WB from the estimate, R_d = R_WB_des from eq. 16, ω = body rate in B, ω_d = 0):
//   e_R = ½ vee(R_dᵀ R − Rᵀ R_d),   e_ω = ω − Rᵀ R_d ω_d = ω
//   M_I ← clamp(M_I − k_i K_R e_R dt, ±M_I,max)      (only while integrating: airborne; per axis)
//   M_B = −K_R e_R − K_ω e_ω + M_I + ω × J ω                               [N·m, body FRD]
// The integral term is what makes the loop "high-gain" against a constant moment: without it a
// disturbance M_d (the contact force at the probe, offset from the centre of mass) leaves a steady
// attitude error e_R = M_d / K_R, which tilts the thrust and biases the contact force; with it the
// steady error is zero — as long as the moment is within M_I,max: make_config() derives that bound
// from the rotors' moment authority (authority.hpp), so that no contact the vehicle can hold is
// left to the PD term. Stability of the linearised loop J s³ + K_ω s² + K_R s + k_i K_R needs
// k_i < K_ω / J = 2 ζ ω_n (Routh), checked at construction.
// with diagonal gains set from a natural frequency and damping ratio per axis on the linearised
// J ė_ω = −K_R e_R − K_ω e_ω: K_R = J ω_n², K_ω = 2 ζ ω_n J. e_R is the sine-like SO(3) error; it is
// continuous everywhere and the law is almost-globally stable (the equilibrium 180° away is unstable).
#pragma once

#include "hil/control/authority.hpp"
#include "hil/control/param_table.hpp"
#include "hil/control/types.hpp"

namespace hil::control {

struct AttitudeControlParams {
  // Defaults: the parameter table's (param_table.hpp); the integral's bound as make_config derives it.
  Vec3 inertia_kg_m2 = Vec3(param_default(ParamId::vehicle_ixx), param_default(ParamId::vehicle_iyy),
                            param_default(ParamId::vehicle_izz));       ///< J = diag, body FRD, > 0
  double omega_n_roll_pitch_rad_s = param_default(ParamId::att_wn_rp);  ///< > 0
  double omega_n_yaw_rad_s = param_default(ParamId::att_wn_yaw);        ///< > 0
  double zeta = param_default(ParamId::att_zeta);                       ///< > 0
  double integral_gain_1_s =
      param_default(ParamId::att_ki);  ///< k_i >= 0, < 2 ζ ω_n on every axis (0: PD only)
  Vec3 integral_limit_N_m =
      default_authority().integral_limit_N_m;  ///< per-axis bound of M_I, >= 0 (authority.hpp derives it)
};

class AttitudeControl {
 public:
  /// Throws std::invalid_argument naming the field.
  explicit AttitudeControl(const AttitudeControlParams& params);

  /// Body moments M_B [N·m] for the attitude q_WB, body rate omega_B [rad/s] and setpoint q_WB_des.
  /// With integrate (the vehicle is airborne) the integral term advances by dt [s]; otherwise it is
  /// held.
  Vec3 moments(const Quat& q_WB, const Vec3& omega_B, const Quat& q_WB_des, double dt = 0.0,
               bool integrate = false);
  /// Clears the integral term (disarm, mode changes that restart flight).
  void reset_integral() { m_i_.setZero(); }
  [[nodiscard]] const Vec3& integral_moment() const { return m_i_; }

  /// The SO(3) error e_R (exposed for tests).
  static Vec3 attitude_error(const Mat3& R, const Mat3& R_d);

  const Vec3& k_R() const { return k_R_; }
  const Vec3& k_omega() const { return k_omega_; }

 private:
  Vec3 inertia_;
  Vec3 k_R_;
  Vec3 k_omega_;
  double k_i_ = 0.0;
  Vec3 m_i_max_ = Vec3::Zero();
  Vec3 m_i_ = Vec3::Zero();
};

}  // namespace hil::control
