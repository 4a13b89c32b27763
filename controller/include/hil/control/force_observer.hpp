// Force observer (eq. 19) and the contact-force limit (docs/controller.md, "The cascade", "Authority").
//
// Observer. Eq. 19 is the closed loop m v̇_r + K_d^r v_r + K_p^r (p_r − p_r*) = f_ext; since
// eq. 18's u = −K_p^r (p_r − p_r*) − K_d^r v_r, it reads f̂_ext = m v̇_r − u, where u is the force the
// vehicle really makes besides gravity compensation. The controller evaluates it with the u that
// the rotors realise: u = f R̂ (0, 0, −1)ᵀ + m g ẑ (eq. 14), f the collective thrust the mixer made
// in the previous step (after any saturation) and R̂ the estimated attitude at the sample. So
// neither a saturated command nor an attitude that lags its setpoint (a contact moment the attitude
// loop is still working off) is mistaken for an external force: with v̇_r from the same R̂, the
// estimate is R̂ (m f_B + f e₃), the accelerometer's specific force beyond the thrust, in W.
// v̇_r [m/s², W] comes from the estimator's acceleration, i.e. the accelerometer's specific force
// rotated into W plus g ẑ: a measurement of v̇_r, not a numerical derivative of v_r. Filter: the raw
// sum x = m v̇_r − u goes through one first-order low-pass with time constant tau_s, discretised
// exactly for x held over the step: y⁺ = y + (1 − e^{−dt/τ}) (x − y). A constant external force is
// therefore recovered exactly in steady state, with lag τ. Output f̂_ext [N] in W (NED).
//
// Force limit (beyond the paper). In steady state eq. 20 gives, per axis, K_p^r (p_r − p_v) = f_ext
// and K_p^v (p_v − p_r) = f_v, so f_ext,pred = −(K_p^r / K_p^v) f_v. With a bound F_max > 0 the
// commanded f_v is multiplied by
//   s_pred = min(1, F_max / |f_ext,pred(f_v)|)       so the predicted force is ≤ F_max, and by
//   σ ∈ [0, 1], an integrator on the estimate:      σ̇ = −(|f̂_ext| − F_max)/(F_max τ_σ) while
//   |f̂_ext| > F_max, σ̇ = (1 − σ)/τ_σ otherwise,
// so that model errors (mass, anchors, a wall that is not where the prediction assumes) cannot hold
// the estimated force above the bound either. Transient impact peaks are not bounded by this (they
// depend on the approach speed); only the force the operator's f_v sustains is.
//
// The bound F_max (applied_force_bound, the one rule: the controller applies it, the harness judges
// runs by it): the smallest of the operator's bound (the interaction command's contact-force limit)
// and fl.max_force among those > 0, never above the vehicle's contact-force capacity F_cap
// (authority.hpp); with neither given, F_cap itself, so that f_v never asks for more than the
// vehicle can hold. None when the gains cannot limit (K_p^r or K_p^v zero on an axis).
#pragma once

#include <cmath>

#include "hil/control/param_table.hpp"
#include "hil/control/types.hpp"

namespace hil::control {

struct ForceObserverParams {
  // Defaults: the parameter table's (param_table.hpp).
  double mass_kg = param_default(ParamId::vehicle_mass);  ///< m, > 0
  double tau_s = param_default(ParamId::fo_tau);          ///< low-pass time constant, > 0
};

class ForceObserver {
 public:
  explicit ForceObserver(const ForceObserverParams& params);
  /// vdot_r_W: vehicle acceleration [m/s²]; u_applied_W: the realised eq. 18 force [N].
  /// Non-finite inputs leave the estimate unchanged and return false.
  bool update(const Vec3& vdot_r_W, const Vec3& u_applied_W, double dt_s);
  void reset(const Vec3& f_W = Vec3::Zero()) { f_hat_W_ = f_W; }
  const Vec3& f_ext_hat_W() const { return f_hat_W_; }

 private:
  ForceObserverParams p_;
  Vec3 f_hat_W_ = Vec3::Zero();
  double cached_dt_s_ = -1.0;
  double alpha_ = 0.0;
};

struct ForceLimitParams {
  // Defaults: the parameter table's (param_table.hpp); the capacity, derived, is unbounded.
  double max_force_N = param_default(ParamId::fl_max_force);  ///< fl.max_force; 0 = not set
  Vec3 kp_r_N_m = Vec3(param_default(ParamId::imp_x_kp), param_default(ParamId::imp_y_kp),
                       param_default(ParamId::imp_z_kp));  ///< K_p^r per axis, > 0 when enabled
  Vec3 kp_v_N_m = Vec3(param_default(ParamId::vm_x_stiffness), param_default(ParamId::vm_y_stiffness),
                       param_default(ParamId::vm_z_stiffness));  ///< K_p^v per axis, > 0 when enabled
  double tau_s = param_default(ParamId::fl_tau);                 ///< τ_σ, > 0
  double capacity_N =
      INFINITY;  ///< F_cap (derived: authority.hpp; make_config sets it); infinite = not bounded
};

/// The bound on the sustained contact force |f_ext| the controller applies [N], 0 = none (the rule
/// above): operator_N the command's bound (0 = none), max_force_N fl.max_force (0 = none),
/// capacity_N the vehicle's capacity (infinite = none), gains_allow_limit K_p^r, K_p^v > 0 on every
/// axis.
double applied_force_bound(double operator_N, double max_force_N, double capacity_N, bool gains_allow_limit);

class ForceLimit {
 public:
  explicit ForceLimit(const ForceLimitParams& params);
  /// The f_v to apply for the commanded f_v_cmd_W given the current estimate f_ext_hat_W.
  Vec3 limit(const Vec3& f_v_cmd_W, const Vec3& f_ext_hat_W, double dt_s);
  /// Predicted steady-state external force for f_v (the relation above, per axis).
  Vec3 predicted_f_ext(const Vec3& f_v_W) const;
  /// True if `f_op_N` can be the operator's bound: finite and ≥ 0, and when > 0 the gains must
  /// allow a limit (K_p^r, K_p^v > 0 on every axis, τ_σ > 0).
  bool accepts_operator_bound(double f_op_N) const;
  /// The operator's bound F_op [N] (the interaction command's contact-force limit; 0 = none). The
  /// bound in force is applied_force_bound(F_op, max_force_N, capacity_N). Returns false and
  /// changes nothing if !accepts_operator_bound(f_op_N).
  bool set_operator_bound(double f_op_N);
  /// The bound in force [N]; 0 = none.
  double bound_N() const;
  double operator_bound_N() const { return operator_bound_N_; }
  bool enabled() const { return bound_N() > 0.0; }
  /// New gains, bound and time constant with the integrator state and the operator's bound kept
  /// (a change of parameters in flight). Refused (false, nothing changed) if `params` are invalid
  /// or could no longer honour the operator's bound (it needs K_p^r, K_p^v > 0 on every axis).
  bool retune(const ForceLimitParams& params);
  double sigma() const { return sigma_; }
  bool active() const { return active_; }
  void reset() {
    sigma_ = 1.0;
    active_ = false;
  }

 private:
  ForceLimitParams p_;
  bool gains_allow_limit_ = false;
  double operator_bound_N_ = 0.0;
  double sigma_ = 1.0;
  bool active_ = false;
};

}  // namespace hil::control
