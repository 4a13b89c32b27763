// Thrust and attitude map: eq. 16, from the impedance force u to a collective thrust and an attitude.
//
// The translational dynamics (eq. 14, W = NED, ẑ = +z_W down, thrust along −z_B):
//   m v̇_r = m g ẑ + f R_WB [0, 0, −1]ᵀ + f_ext
// Eq. 16 chooses f and the attitude so that the thrust vector equals w := u − m g ẑ:
//   f [S_θ, −S_φ C_θ, −C_φ C_θ]ᵀ = u − m g ẑ                                            (eq. 16)
// which turns eq. 14 into m v̇_r = u + f_ext (eq. 17). Solution: f = |w|, θ = asin(w_x / f),
// φ = atan2(−w_y, −w_z); it exists iff |w| > 0.
//
// Two notes on the paper's printing, resolved from eq. 14:
// - Sign typo: the text after eq. 16 says it is well defined for |u + m g ẑ| > 0; eq. 14 needs the
//   thrust vector to be u − m g ẑ, so the singular case is u = m g ẑ (commanded free fall, f = 0).
//   We reject |u − m g ẑ| < singular_thrust_N with ThrustFlags::kSingular.
// - Angle signs: eq. 15 as printed is f·(−R e₃) for R = R_x(−φ) R_y(−θ) R_z(ψ), i.e. the paper's φ,
//   θ are the negatives of the usual right-handed roll and pitch (for small angles the usual NED
//   convention gives thrust x ≈ −f·pitch, y ≈ +f·roll). phi_rad/theta_rad below are the paper's eq. 16
//   angles, reported for reference; what flies is q_WB_des, built geometrically so that its body z
//   axis is b₃ = −w/|w| (the physics of eq. 14, convention-free) and its ZYX yaw equals ψ:
//   b₂c = [−sin ψ, cos ψ, 0], b₁ = (b₂c × b₃)/|b₂c × b₃|, b₂ = b₃ × b₁, R_WB = [b₁ b₂ b₃].
//
// Limits (beyond the paper, applied in this order, each flagged): the tilt of w from −ẑ is limited
// to tilt_max_rad by scaling its horizontal part (the vertical part is kept, so altitude has
// priority); then f is clamped to [thrust_min_N, thrust_max_N] keeping the direction. u_applied_W is
// the u that the output really realises (w_applied + m g ẑ): the force observer uses it.
#pragma once

#include <cstdint>

#include "hil/control/param_table.hpp"
#include "hil/control/types.hpp"

namespace hil::control {

struct ThrustAttitudeParams {
  // Defaults: the parameter table's (param_table.hpp).
  double mass_kg = param_default(ParamId::vehicle_mass);  ///< m (eq. 13), > 0
  double gravity_m_s2 = param_default(ParamId::vehicle_gravity);
  double thrust_min_N = param_default(ParamId::thrust_min);       ///< lower clamp of f, ≥ 0
  double thrust_max_N = default_thrust_max_N();                   ///< upper clamp of f, > thrust_min_N
  double tilt_max_rad = param_default(ParamId::thrust_tilt_max);  ///< in (0, π/2)
  double singular_thrust_N =
      param_default(ParamId::thrust_singular);  ///< |u − m g ẑ| below this is the singular case, > 0
};

namespace thrust_flags {
inline constexpr uint8_t kTiltLimited = 1u << 0;
inline constexpr uint8_t kThrustClampedLow = 1u << 1;
inline constexpr uint8_t kThrustClampedHigh = 1u << 2;
inline constexpr uint8_t kSingular = 1u << 3;  ///< |u − m g ẑ| ≈ 0: output is level attitude at thrust_min
inline constexpr uint8_t kNonFinite = 1u << 4;  ///< u or yaw not finite: output is level at thrust_min
}  // namespace thrust_flags

struct ThrustAttitude {
  double thrust_N = 0.0;   ///< f ≥ 0 along −z_B
  double phi_rad = 0.0;    ///< eq. 16's φ (paper sign convention, see above)
  double theta_rad = 0.0;  ///< eq. 16's θ
  Quat q_WB_des = Quat::Identity();
  Vec3 u_applied_W = Vec3::Zero();  ///< the u realised by (f, q_WB_des)
  uint8_t flags = 0;                ///< thrust_flags
};

class ThrustAttitudeMap {
 public:
  /// Throws std::invalid_argument naming the field.
  explicit ThrustAttitudeMap(const ThrustAttitudeParams& params);

  /// Solves eq. 16 for u_W [N] (W) and the yaw setpoint yaw_rad. Never throws or allocates.
  ThrustAttitude solve(const Vec3& u_W, double yaw_rad) const;

  /// Builds R_WB with body z axis b3_W (unit) and ZYX yaw ψ (see the header comment).
  static Quat attitude_from_b3_yaw(const Vec3& b3_W, double yaw_rad);

  const ThrustAttitudeParams& params() const { return p_; }

 private:
  ThrustAttitudeParams p_;
};

}  // namespace hil::control
