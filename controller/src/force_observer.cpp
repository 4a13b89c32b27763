#include "hil/control/force_observer.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace hil::control {

ForceObserver::ForceObserver(const ForceObserverParams& p) : p_(p) {
  if (!(std::isfinite(p.mass_kg) && p.mass_kg > 0))
    throw std::invalid_argument("force observer: mass_kg must be > 0");
  if (!(std::isfinite(p.tau_s) && p.tau_s > 0))
    throw std::invalid_argument("force observer: tau_s must be > 0");
}

bool ForceObserver::update(const Vec3& vdot_r_W, const Vec3& u_applied_W, double dt_s) {
  if (!all_finite(vdot_r_W) || !all_finite(u_applied_W) || !(std::isfinite(dt_s) && dt_s > 0)) return false;
  if (dt_s != cached_dt_s_) {
    alpha_ = 1.0 - std::exp(-dt_s / p_.tau_s);
    cached_dt_s_ = dt_s;
  }
  const Vec3 raw = p_.mass_kg * vdot_r_W - u_applied_W;  // eq. 19
  f_hat_W_ += alpha_ * (raw - f_hat_W_);
  return true;
}

ForceLimit::ForceLimit(const ForceLimitParams& p) : p_(p) {
  if (!(std::isfinite(p.max_force_N) && p.max_force_N >= 0))
    throw std::invalid_argument("force limit: max_force_N must be >= 0");
  gains_allow_limit_ = all_finite(p.kp_r_N_m) && p.kp_r_N_m.minCoeff() > 0 && all_finite(p.kp_v_N_m) &&
                       p.kp_v_N_m.minCoeff() > 0 && std::isfinite(p.tau_s) && p.tau_s > 0;
  if (p.max_force_N > 0) {
    if (!(all_finite(p.kp_r_N_m) && p.kp_r_N_m.minCoeff() > 0))
      throw std::invalid_argument("force limit: needs imp.*.kp > 0 on every axis");
    if (!(all_finite(p.kp_v_N_m) && p.kp_v_N_m.minCoeff() > 0))
      throw std::invalid_argument("force limit: needs vm.*.stiffness > 0 on every axis");
    if (!(std::isfinite(p.tau_s) && p.tau_s > 0))
      throw std::invalid_argument("force limit: tau_s must be > 0");
  }
}

bool ForceLimit::retune(const ForceLimitParams& params) {
  try {
    const ForceLimit next(params);
    if (operator_bound_N_ > 0 && !next.gains_allow_limit_) return false;
    p_ = next.p_;
    gains_allow_limit_ = next.gains_allow_limit_;
    return true;
  } catch (const std::invalid_argument&) {
    return false;
  }
}

Vec3 ForceLimit::predicted_f_ext(const Vec3& f_v_W) const {
  return -p_.kp_r_N_m.cwiseQuotient(p_.kp_v_N_m).cwiseProduct(f_v_W);
}

bool ForceLimit::accepts_operator_bound(double f_op_N) const {
  return std::isfinite(f_op_N) && f_op_N >= 0 && (f_op_N == 0 || gains_allow_limit_);
}

bool ForceLimit::set_operator_bound(double f_op_N) {
  if (!accepts_operator_bound(f_op_N)) return false;
  operator_bound_N_ = f_op_N;
  return true;
}

double applied_force_bound(double operator_N, double max_force_N, double capacity_N, bool gains_allow_limit) {
  if (!gains_allow_limit) return 0.0;
  double b = capacity_N >= 0 ? capacity_N : INFINITY;
  if (operator_N > 0) b = std::min(b, operator_N);
  if (max_force_N > 0) b = std::min(b, max_force_N);
  return std::isfinite(b) ? b : 0.0;
}

double ForceLimit::bound_N() const {
  return applied_force_bound(operator_bound_N_, p_.max_force_N, p_.capacity_N, gains_allow_limit_);
}

Vec3 ForceLimit::limit(const Vec3& f_v_cmd_W, const Vec3& f_ext_hat_W, double dt_s) {
  active_ = false;
  if (!enabled()) return f_v_cmd_W;
  const double fmax = bound_N();
  if (all_finite(f_ext_hat_W) && std::isfinite(dt_s) && dt_s > 0) {
    const double est = f_ext_hat_W.norm();
    if (est > fmax)
      sigma_ -= dt_s / p_.tau_s * (est - fmax) / fmax;
    else
      sigma_ += dt_s / p_.tau_s * (1.0 - sigma_);
    sigma_ = std::clamp(sigma_, 0.0, 1.0);
  }
  const double pred = predicted_f_ext(f_v_cmd_W).norm();
  const double s_pred = pred > fmax ? fmax / pred : 1.0;
  active_ = s_pred < 1.0 || sigma_ < 1.0 - 1e-9;
  return sigma_ * s_pred * f_v_cmd_W;
}

}  // namespace hil::control
