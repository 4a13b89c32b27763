// The virtual mass: the outer loop of the modified impedance controller.
//
// Law, per axis (one scalar ODE for each world axis x, y, z of NED):
//
//   quadrotor form, eq. 20 second line (absolute damping):
//     m_v v̇_v + K_d^v v_v + K_p^v (p_v − p_r) + k_a (p_v − p_a) = f_v
//   generic form, eq. 10 with f̂_v = −d_v2 ẋ_v + f_v (relative damping d_v plus absolute d_v2):
//     m_v v̇_v + d_v (v_v − v_r) + d_v2 v_v + k_v (p_v − p_r) + k_a (p_v − p_a) = f_v
//
// p_v, v_v: virtual-mass position [m] and velocity [m/s] in W; p_r, v_r: the vehicle's (the real
// mass's) position and velocity in W; f_v: the operator's force on the virtual mass [N]; p_a: the
// anchor reference [m]. The anchor stiffness k_a [N/m] is not in the paper: 0 reproduces it (x and
// y); on z it holds the altitude near p_a. K_p^v ≡ k_v [N/m], K_d^v ≡ d_v2 [N·s/m] (absolute),
// d_v [N·s/m] (relative, generic form only).
//
// Integration (step): the vehicle state p_r, v_r and the inputs f_v, p_a are held constant over the
// step (zero-order hold, which is what a sampled controller sees), and the remaining linear ODE
//   ẋ = A x + b,  x = [p_v, v_v],  A = [[0, 1], [−(k_v + k_a)/m_v, −(d_v + d_v2)/m_v]],
//   b = [0, (f_v + d_v v_r + k_v p_r + k_a p_a)/m_v]
// is integrated EXACTLY: x⁺ = Φ x + Γ b_2 with Φ = e^{A h}, Γ = ∫₀ʰ e^{A s} ds e₂, both taken from
// the exponential of the augmented 3×3 matrix [[A h, e₂ h], [0, 0]] (scaling and squaring with a
// 16-term Taylor series, error < 1e-15 relative). This is stable for every h > 0 and every
// non-negative parameter set (including k = 0 or d = 0). Φ and Γ are cached per step size; a new
// step size costs one 3×3 exponential, no allocation.
#pragma once

#include <array>
#include <cstdint>

#include "hil/control/param_table.hpp"
#include "hil/control/types.hpp"

namespace hil::control {

enum class Coupling : uint8_t {
  kQuadrotor = 0,  ///< eq. 20: absolute damping K_d^v v_v only (damping_rel is ignored)
  kGeneric = 1,    ///< eqs. 8/10: relative damping d_v (v_v − v_r) plus absolute d_v2 v_v
};

struct VirtualMassAxisParams {
  // Defaults: the parameter table's x axis (param_table.hpp; make_config sets each axis from its rows).
  double mass_kg = param_default(ParamId::vm_x_mass);  ///< m_v > 0
  double stiffness_N_m =
      param_default(ParamId::vm_x_stiffness);  ///< K_p^v = k_v ≥ 0, the spring to the vehicle
  double damping_abs_Ns_m =
      param_default(ParamId::vm_x_damping_abs);  ///< K_d^v = d_v2 ≥ 0, damping of the absolute velocity v_v
  double damping_rel_Ns_m =
      param_default(ParamId::vm_x_damping_rel);  ///< d_v ≥ 0, damping of v_v − v_r (generic form only)
  double anchor_N_m =
      param_default(ParamId::vm_x_anchor);  ///< k_a ≥ 0, the spring toward the anchor reference p_a
};

/// The per-step inputs of one axis (held over the step).
struct VirtualMassAxisInput {
  double p_r_m = 0.0;       ///< vehicle position
  double v_r_m_s = 0.0;     ///< vehicle velocity
  double f_v_N = 0.0;       ///< operator force on the virtual mass
  double p_anchor_m = 0.0;  ///< anchor reference (used only when anchor_N_m > 0)
};

struct AxisState {
  double p_m = 0.0;
  double v_m_s = 0.0;
};

enum class StepStatus : uint8_t { kOk = 0, kBadStep, kNonFinite };

/// One axis of the virtual mass.
class VirtualMassAxis {
 public:
  /// Throws std::invalid_argument naming the field ("<prefix>mass_kg must be > 0 ...").
  VirtualMassAxis(const VirtualMassAxisParams& params, Coupling coupling, const char* name_prefix = "");

  /// The law: v̇_v for the state s and the inputs (the right-hand side of eq. 20 / eq. 10 over m_v).
  double acceleration(const AxisState& s, const VirtualMassAxisInput& in) const;

  /// Advances the held state by dt_s with the exact zero-order-hold discretisation above.
  /// dt_s must be finite and > 0; inputs must be finite. Otherwise the state is unchanged and the
  /// status says why.
  StepStatus step(const VirtualMassAxisInput& in, double dt_s);

  /// Bumpless (re)initialisation, e.g. at the vehicle's state on a mode switch.
  void reset(const AxisState& s) { state_ = s; }
  const AxisState& state() const { return state_; }
  const VirtualMassAxisParams& params() const { return p_; }
  Coupling coupling() const { return coupling_; }

 private:
  void discretise(double dt_s);

  VirtualMassAxisParams p_;
  Coupling coupling_;
  double d_rel_;  // d_v actually used (0 in the quadrotor form)
  AxisState state_{};
  double cached_dt_s_ = -1.0;
  std::array<double, 4> phi_{};    // Φ row-major
  std::array<double, 2> gamma_{};  // Γ
};

/// Inputs of the three-axis virtual mass (world frame W).
struct VirtualMassInput {
  Vec3 p_r_W = Vec3::Zero();
  Vec3 v_r_W = Vec3::Zero();
  Vec3 f_v_W = Vec3::Zero();
  Vec3 p_anchor_W = Vec3::Zero();
};

/// The virtual mass of the quadrotor: three independent axes of VirtualMassAxis (eq. 20 is diagonal
/// in W when K_p^v, K_d^v are diagonal, as here).
class VirtualMass {
 public:
  VirtualMass(const std::array<VirtualMassAxisParams, 3>& axes, Coupling coupling);

  StepStatus step(const VirtualMassInput& in, double dt_s);
  void reset(const Vec3& p_W, const Vec3& v_W);
  Vec3 p_W() const { return {ax_[0].state().p_m, ax_[1].state().p_m, ax_[2].state().p_m}; }
  Vec3 v_W() const { return {ax_[0].state().v_m_s, ax_[1].state().v_m_s, ax_[2].state().v_m_s}; }
  const VirtualMassAxis& axis(int i) const { return ax_[static_cast<size_t>(i)]; }

 private:
  std::array<VirtualMassAxis, 3> ax_;
};

/// exp(M) of a 3×3 matrix by scaling and squaring (16-term Taylor). Exposed for tests.
Mat3 expm3(const Mat3& m);

}  // namespace hil::control
