// Mixer (eq. 12) and the rotor thrust → speed → ESC command map.
//
// Eq. 12: [f, M_x, M_y, M_z]ᵀ = T_M f_p, f_p = rotor thrusts [N]. With rotor i at (x_i, y_i) in body
// FRD, thrust f_i along −z_B and reaction torque s_i k_m ω_i² = s_i (k_m/k_f) f_i about +z_B:
//   row f:   1                      (collective thrust magnitude, along −z_B)
//   row M_x: −y_i                   (moment of (0, 0, −f_i) at (x_i, y_i, 0): (−y_i f_i, x_i f_i, 0))
//   row M_y: +x_i
//   row M_z: s_i k_m / k_f
// The mixer applies T_M⁻¹ (checked invertible at construction) with rotor limits
// [f_min, f_max] = [k_f ω_min², k_f ω_max²] and this saturation priority:
//   1. roll/pitch (M_x, M_y): if their differential thrusts alone span more than f_max − f_min,
//      they are scaled down together (direction kept)                       → kRollPitchScaled
//   2. collective f: shifted (uniformly, every rotor's share of f is equal) until every rotor is
//      inside the limits                                        → kCollectiveReduced / Raised
//   3. yaw M_z: scaled by the largest α ∈ [0, 1] that keeps every rotor inside → kYawReduced
// So collective thrust and roll/pitch are kept before yaw, and roll/pitch before collective (the
// attitude keeps the vehicle upright; without it the thrust is useless).
// Precondition on the layout: each rotor's share of collective thrust (column 0 of T_M⁻¹) is equal,
// true for the symmetric "+" and "x" layouts; checked at construction.
//
// ESC map: ω_i = sqrt(f_i / k_f), command = round(8191 · ω_i / ω_max) in [0, 8191] (the ESC's
// target speed is ω_max · cmd / 8191; cmd ≤ 0 stops the motor). Motor time constants are ignored.
#pragma once

#include <array>
#include <cstdint>

#include "hil/control/param_table.hpp"
#include "hil/control/types.hpp"

namespace hil::control {

inline constexpr int kRotorCount = 4;
inline constexpr int kEscCommandMax = 8191;  // int14 max; RawCommand cmd[i] for ESC i

struct RotorParams {
  // Defaults: the parameter table's (param_table.hpp).
  std::array<double, 4> x_m{param_default(ParamId::rotor0_x), param_default(ParamId::rotor1_x),
                            param_default(ParamId::rotor2_x),
                            param_default(ParamId::rotor3_x)};  ///< rotor positions in body FRD
  std::array<double, 4> y_m{param_default(ParamId::rotor0_y), param_default(ParamId::rotor1_y),
                            param_default(ParamId::rotor2_y), param_default(ParamId::rotor3_y)};
  std::array<int, 4> spin{
      static_cast<int>(param_default(ParamId::rotor0_spin)),
      static_cast<int>(param_default(ParamId::rotor1_spin)),
      static_cast<int>(param_default(ParamId::rotor2_spin)),
      static_cast<int>(param_default(ParamId::rotor3_spin))};  ///< s_i: reaction torque sign about +z_B
  double k_f = param_default(ParamId::rotor_k_f);              ///< thrust constant [N/(rad/s)²]
  double k_m = param_default(ParamId::rotor_k_m);              ///< drag torque constant [N·m/(rad/s)²]
  double omega_max_rad_s = param_default(ParamId::rotor_omega_max);  ///< speed at command 8191
  double omega_min_armed_rad_s =
      param_default(ParamId::rotor_omega_min);  ///< idle speed while armed (lower rotor limit)
};

namespace mixer_flags {
inline constexpr uint8_t kRollPitchScaled = 1u << 0;
inline constexpr uint8_t kCollectiveReduced = 1u << 1;
inline constexpr uint8_t kCollectiveRaised = 1u << 2;
inline constexpr uint8_t kYawReduced = 1u << 3;
}  // namespace mixer_flags

struct MixerOutput {
  Vec4 rotor_thrust_N = Vec4::Zero();
  Vec4 wrench_achieved = Vec4::Zero();  ///< T_M f_p: [f, M_x, M_y, M_z]
  uint8_t flags = 0;
};

class Mixer {
 public:
  /// Throws std::invalid_argument naming the field.
  explicit Mixer(const RotorParams& params);

  /// Rotor thrusts for thrust_N (along −z_B) and body moments M_B, with the saturation above.
  MixerOutput mix(double thrust_N, const Vec3& M_B) const;

  /// ESC command for one rotor thrust (the map above).
  int16_t esc_command(double rotor_thrust_N) const;
  /// The speed and thrust an ESC command produces (the inverse map, used by tests and plants).
  double speed_of_command(int cmd) const;

  const Mat4& T_M() const { return T_M_; }
  const Mat4& T_M_inv() const { return T_M_inv_; }
  double rotor_thrust_min_N() const { return f_min_; }
  double rotor_thrust_max_N() const { return f_max_; }
  const RotorParams& params() const { return p_; }

 private:
  RotorParams p_;
  Mat4 T_M_;
  Mat4 T_M_inv_;
  double f_min_;
  double f_max_;
};

}  // namespace hil::control
