// Authority: how much contact force the vehicle can hold, and the limits of the cascade that decide
// it, derived from the vehicle's parameters (make_config() computes it once; `hil-controller
// --print-params` prints it).
//
// The steady contact (the paper's Figure 8): the vehicle presses its contact point p_e (the paper's
// F_e, vehicle.contact_*, body FRD) on a vertical wall with a force F, facing the wall (zero yaw
// offset; the push along d̂, the horizontal direction of p_e in the body, body x when p_e has none).
// At rest eq. 14 balances: the thrust vector is w = F d̂ − m g ẑ, so
//   tilt θ(F) = atan(F / (m g)),   thrust T(F) = sqrt(F² + (m g)²),
// the attitude R(F) is eq. 16's for w (ThrustAttitudeMap::attitude_from_b3_yaw), and the wall's
// force −F d̂ at the contact point makes the moment (eq. 13's R_e f_ext × p_e term)
//   M_B(F) = R(F)ᵀ ((R(F) p_e) × (−F d̂))                                        [N·m, body FRD]
// which the attitude loop's integral must carry (attitude_control.hpp: a moment the integral cannot
// carry leaves an attitude error M / K_R, which tilts the thrust and biases the force). And a small
// rotation δ of the body turns the contact point under the fixed wall force f_B = Rᵀ(−F d̂):
//   M_B(δ) = M_B + S δ,   S = [p_e]× [f_B]×
// so the contact is a negative spring on the attitude where S_ii > 0: pressing F at a point L ahead
// of the centre of mass gives S = diag(0, L F, L F) (level): the vehicle buckles in yaw (and pitch)
// like a pushed stick unless the attitude loop's stiffness K_R,i = J_i ω_n,i² is the larger (the
// integral does not help: J s³ + K_ω s² + (K_R − S) s + k_i K_R needs K_R > S). The lateral
// position (unanchored in the paper's law) gives no restoring force.
//
// Limits, each with the headroom kAuthorityHeadroom (80%: the rest is for the loops' transients):
//   tilt       θ(F) ≤ 0.8 · thrust.tilt_max
//   thrust     T(F) ≤ thrust.max_fraction · 4 k_f ω_max²
//   rotors     the rotor thrusts T_M⁻¹ [T(F), M_B(F) / 0.8] all within [k_f ω_min², k_f ω_max²] (eq. 12:
//              the mixer can make 1.25 M_B at that thrust without saturating)
//   integral   |M_B,i(F)| ≤ 0.8 · M_I,max,i on every axis (only with att.integral_gain > 0)
//   stiffness  S_ii(F) ≤ 0.8 · K_R,i on every axis
// The attitude integral's bound M_I,max,i is itself derived: the rotors' moment authority about
// axis i at hover thrust m g (the largest |M_i| whose rotor thrusts stay within their limits, the
// other moments zero), or att.integral_limit where that is set (> 0) and smaller.
// The capacity F_cap is the largest F that meets every limit. The force limit never lets the
// sustained contact force exceed it (force_observer.hpp: applied_force_bound), and a configured
// fl.max_force above it is refused at load with the limit that binds.
#pragma once

#include <string>

#include "hil/control/mixer.hpp"
#include "hil/control/param_table.hpp"
#include "hil/control/types.hpp"

namespace hil::control {

inline constexpr double kAuthorityHeadroom = 0.8;

struct AuthorityInputs {
  // Defaults: the parameter table's (param_table.hpp), derived as make_config derives them.
  double mass_kg = param_default(ParamId::vehicle_mass);
  double gravity_m_s2 = param_default(ParamId::vehicle_gravity);
  double tilt_max_rad = param_default(ParamId::thrust_tilt_max);
  double thrust_max_N = default_thrust_max_N();
  RotorParams rotor;
  double integral_gain_1_s = param_default(ParamId::att_ki);
  double integral_cap_N_m = param_default(
      ParamId::att_ki_limit);  ///< att.integral_limit: > 0 caps the derived bound; 0 = derived only
  /// The attitude loop's stiffness J ω_n² per body axis.
  Vec3 k_R_N_m_rad = Vec3(param_default(ParamId::vehicle_ixx) * sq(param_default(ParamId::att_wn_rp)),
                          param_default(ParamId::vehicle_iyy) * sq(param_default(ParamId::att_wn_rp)),
                          param_default(ParamId::vehicle_izz) * sq(param_default(ParamId::att_wn_yaw)));
  Vec3 contact_B_m =
      Vec3(param_default(ParamId::vehicle_contact_x), param_default(ParamId::vehicle_contact_y),
           param_default(ParamId::vehicle_contact_z));  ///< p_e

 private:
  static constexpr double sq(double x) { return x * x; }
};

/// The steady contact at force F (the relations above).
struct ContactLoad {
  double force_N = 0.0;
  double tilt_rad = 0.0;
  double thrust_N = 0.0;
  Vec3 moment_B_N_m = Vec3::Zero();
  Vec3 stiffness_B_N_m_rad = Vec3::Zero();  ///< diag(S): > 0 is a negative spring on that axis
};

struct Authority {
  Vec3 moment_hover_N_m = Vec3::Zero();    ///< rotors' moment authority per body axis at hover
  Vec3 integral_limit_N_m = Vec3::Zero();  ///< M_I,max per axis, what the attitude loop uses
  double capacity_N = 0.0;                 ///< F_cap
  std::string limited_by;                  ///< the limit that binds at F_cap, with its parameters
  ContactLoad at_capacity;
};

/// The steady contact load at force F.
ContactLoad contact_load(const AuthorityInputs& in, double force_N);
/// The largest |M_i| about body axis i (0 roll, 1 pitch, 2 yaw) at collective thrust T with the other
/// moments zero, every rotor thrust within [f_min, f_max] of the mixer.
double moment_authority(const Mixer& mixer, double thrust_N, int axis);
/// Everything above. Throws std::invalid_argument if the mixer cannot be built (see Mixer).
Authority compute_authority(const AuthorityInputs& in);
/// compute_authority(AuthorityInputs{}): the authority of the table's defaults (computed once).
const Authority& default_authority();

}  // namespace hil::control
