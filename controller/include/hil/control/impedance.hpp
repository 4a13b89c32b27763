// Position impedance: the inner translational loop (the "real mass" side of the coupling).
//
// Law, eq. 18 (absolute damping, the quadrotor):
//   u = −K_p^r (p_r − p_r*) − K_d^r v_r
// and the relative-damping form of eq. 9 (the generic system and the 1-D benchmark):
//   u = −k_r (p_r − p_r*) − d_r (v_r − v_r*)
// u [N] is the force the vehicle is asked to produce besides gravity compensation, in W (NED): with
// eq. 16 the closed loop becomes m v̇_r = u + f_ext (eq. 17), i.e. eq. 19. p_r, v_r: vehicle position
// [m] and velocity [m/s]; p_r*, v_r*: the reference (the virtual mass's p_v, v_v in interaction
// mode, eq. 20's p_r* := p_v). K_p^r [N/m] and K_d^r [N·s/m] are diagonal (per axis).
#pragma once

#include <array>
#include <cstdint>

#include "hil/control/param_table.hpp"
#include "hil/control/types.hpp"

namespace hil::control {

enum class ImpedanceDamping : uint8_t {
  kAbsolute = 0,  ///< eq. 18: −K_d^r v_r
  kRelative = 1,  ///< eq. 9: −d_r (v_r − v_r*)
};

struct ImpedanceAxisParams {
  // Defaults: the parameter table's x axis (param_table.hpp; make_config sets each axis from its rows).
  double kp_N_m = param_default(ParamId::imp_x_kp);   ///< K_p^r ≥ 0
  double kd_Ns_m = param_default(ParamId::imp_x_kd);  ///< K_d^r ≥ 0
};

/// One axis of the impedance law.
class ImpedanceAxis {
 public:
  /// Throws std::invalid_argument naming the field.
  ImpedanceAxis(const ImpedanceAxisParams& params, ImpedanceDamping damping, const char* name_prefix = "");

  /// u for one axis. v_ref is used only in the relative form.
  double force(double p_r, double v_r, double p_ref, double v_ref) const {
    const double v_err = damping_ == ImpedanceDamping::kRelative ? v_r - v_ref : v_r;
    return -p_.kp_N_m * (p_r - p_ref) - p_.kd_Ns_m * v_err;
  }
  const ImpedanceAxisParams& params() const { return p_; }
  ImpedanceDamping damping() const { return damping_; }

 private:
  ImpedanceAxisParams p_;
  ImpedanceDamping damping_;
};

/// Eq. 18 on the three world axes.
class PositionImpedance {
 public:
  PositionImpedance(const std::array<ImpedanceAxisParams, 3>& axes, ImpedanceDamping damping);

  Vec3 force(const Vec3& p_r_W, const Vec3& v_r_W, const Vec3& p_ref_W, const Vec3& v_ref_W) const {
    return {ax_[0].force(p_r_W.x(), v_r_W.x(), p_ref_W.x(), v_ref_W.x()),
            ax_[1].force(p_r_W.y(), v_r_W.y(), p_ref_W.y(), v_ref_W.y()),
            ax_[2].force(p_r_W.z(), v_r_W.z(), p_ref_W.z(), v_ref_W.z())};
  }
  Vec3 kp() const { return {ax_[0].params().kp_N_m, ax_[1].params().kp_N_m, ax_[2].params().kp_N_m}; }
  Vec3 kd() const { return {ax_[0].params().kd_Ns_m, ax_[1].params().kd_Ns_m, ax_[2].params().kd_Ns_m}; }

 private:
  std::array<ImpedanceAxis, 3> ax_;
};

}  // namespace hil::control
