#include "hil/control/virtual_mass.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace hil::control {

namespace {

void require(bool ok, const char* prefix, const char* field, const char* what) {
  if (!ok) throw std::invalid_argument(std::string(prefix) + field + " " + what);
}

}  // namespace

Mat3 expm3(const Mat3& m) {
  // Scale so that the norm is ≤ 0.5, sum the Taylor series, square back. 16 terms at norm 0.5 leave
  // a truncation error below 0.5^17/17! ≈ 2e-20.
  const double norm = m.cwiseAbs().rowwise().sum().maxCoeff();  // infinity norm
  int squarings = 0;
  if (norm > 0.5) squarings = static_cast<int>(std::ceil(std::log2(norm / 0.5)));
  const Mat3 a = m / std::ldexp(1.0, squarings);
  Mat3 sum = Mat3::Identity();
  Mat3 term = Mat3::Identity();
  for (int k = 1; k <= 16; ++k) {
    term = term * a / static_cast<double>(k);
    sum += term;
  }
  for (int i = 0; i < squarings; ++i) sum = sum * sum;
  return sum;
}

VirtualMassAxis::VirtualMassAxis(const VirtualMassAxisParams& p, Coupling coupling, const char* prefix)
    : p_(p), coupling_(coupling), d_rel_(coupling == Coupling::kGeneric ? p.damping_rel_Ns_m : 0.0) {
  require(std::isfinite(p.mass_kg) && p.mass_kg > 0.0, prefix, "mass_kg", "must be finite and > 0");
  require(std::isfinite(p.stiffness_N_m) && p.stiffness_N_m >= 0.0, prefix, "stiffness_N_m",
          "must be finite and >= 0");
  require(std::isfinite(p.damping_abs_Ns_m) && p.damping_abs_Ns_m >= 0.0, prefix, "damping_abs_Ns_m",
          "must be finite and >= 0");
  require(std::isfinite(p.damping_rel_Ns_m) && p.damping_rel_Ns_m >= 0.0, prefix, "damping_rel_Ns_m",
          "must be finite and >= 0");
  require(std::isfinite(p.anchor_N_m) && p.anchor_N_m >= 0.0, prefix, "anchor_N_m",
          "must be finite and >= 0");
  require(coupling == Coupling::kQuadrotor || coupling == Coupling::kGeneric, prefix, "coupling",
          "must be quadrotor or generic");
}

double VirtualMassAxis::acceleration(const AxisState& s, const VirtualMassAxisInput& in) const {
  const double force = in.f_v_N - d_rel_ * (s.v_m_s - in.v_r_m_s) - p_.damping_abs_Ns_m * s.v_m_s -
                       p_.stiffness_N_m * (s.p_m - in.p_r_m) - p_.anchor_N_m * (s.p_m - in.p_anchor_m);
  return force / p_.mass_kg;
}

void VirtualMassAxis::discretise(double h) {
  const double m = p_.mass_kg;
  const double k = p_.stiffness_N_m + p_.anchor_N_m;
  const double d = d_rel_ + p_.damping_abs_Ns_m;
  Mat3 aug = Mat3::Zero();
  aug(0, 1) = h;
  aug(1, 0) = -k / m * h;
  aug(1, 1) = -d / m * h;
  aug(1, 2) = h;  // the held forcing enters v̇ with unit gain (b_2 is an acceleration)
  const Mat3 e = expm3(aug);
  phi_ = {e(0, 0), e(0, 1), e(1, 0), e(1, 1)};
  gamma_ = {e(0, 2), e(1, 2)};
  cached_dt_s_ = h;
}

StepStatus VirtualMassAxis::step(const VirtualMassAxisInput& in, double dt_s) {
  if (!(std::isfinite(dt_s) && dt_s > 0.0)) return StepStatus::kBadStep;
  if (!(std::isfinite(in.p_r_m) && std::isfinite(in.v_r_m_s) && std::isfinite(in.f_v_N) &&
        std::isfinite(in.p_anchor_m)))
    return StepStatus::kNonFinite;
  if (dt_s != cached_dt_s_) discretise(dt_s);
  const double b2 =
      (in.f_v_N + d_rel_ * in.v_r_m_s + p_.stiffness_N_m * in.p_r_m + p_.anchor_N_m * in.p_anchor_m) /
      p_.mass_kg;
  const AxisState s = state_;
  const AxisState next{phi_[0] * s.p_m + phi_[1] * s.v_m_s + gamma_[0] * b2,
                       phi_[2] * s.p_m + phi_[3] * s.v_m_s + gamma_[1] * b2};
  if (!(std::isfinite(next.p_m) && std::isfinite(next.v_m_s))) return StepStatus::kNonFinite;
  state_ = next;
  return StepStatus::kOk;
}

VirtualMass::VirtualMass(const std::array<VirtualMassAxisParams, 3>& axes, Coupling coupling)
    : ax_{VirtualMassAxis(axes[0], coupling, "vm.x."), VirtualMassAxis(axes[1], coupling, "vm.y."),
          VirtualMassAxis(axes[2], coupling, "vm.z.")} {}

StepStatus VirtualMass::step(const VirtualMassInput& in, double dt_s) {
  // Check everything first so that the three axes advance together or not at all.
  if (!(std::isfinite(dt_s) && dt_s > 0.0)) return StepStatus::kBadStep;
  if (!(all_finite(in.p_r_W) && all_finite(in.v_r_W) && all_finite(in.f_v_W) && all_finite(in.p_anchor_W)))
    return StepStatus::kNonFinite;
  const std::array<AxisState, 3> before{ax_[0].state(), ax_[1].state(), ax_[2].state()};
  for (int i = 0; i < 3; ++i) {
    const StepStatus st =
        ax_[static_cast<size_t>(i)].step({in.p_r_W[i], in.v_r_W[i], in.f_v_W[i], in.p_anchor_W[i]}, dt_s);
    if (st != StepStatus::kOk) {
      for (size_t j = 0; j < 3; ++j) ax_[j].reset(before[j]);
      return st;
    }
  }
  return StepStatus::kOk;
}

void VirtualMass::reset(const Vec3& p_W, const Vec3& v_W) {
  for (int i = 0; i < 3; ++i) ax_[static_cast<size_t>(i)].reset({p_W[i], v_W[i]});
}

}  // namespace hil::control
