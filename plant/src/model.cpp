#include "model.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace hil::plant::detail {

BodyWrench rotor_wrench(const VehicleParams& v, const std::array<double, kNumRotors>& omega,
                        const Vec3& w_B) {
  BodyWrench out;
  const double k_m = v.k_m();
  double spin_sum = 0.0;  // Σ s_i ω_i
  for (int i = 0; i < kNumRotors; ++i) {
    const double w2 = omega[i] * omega[i];
    const Vec3 thrust_B(0.0, 0.0, -v.k_f_N_per_rad2_s2 * w2);
    out.force_B += thrust_B;
    out.torque_B += v.rotor_positions_B_m[i].cross(thrust_B);
    out.torque_B.z() += v.rotor_spin[i] * k_m * w2;
    spin_sum += v.rotor_spin[i] * omega[i];
  }
  out.torque_B += (v.rotor_inertia_kg_m2 * spin_sum) * w_B.cross(Vec3::UnitZ());
  return out;
}

BodyWrench drag_wrench(const VehicleParams& v, const Vec3& v_B, const Vec3& w_B) {
  BodyWrench out;
  out.force_B = -v.drag_linear_N_s_m.cwiseProduct(v_B) -
                v.drag_quadratic_N_s2_m2.cwiseProduct(v_B.cwiseAbs().cwiseProduct(v_B));
  out.torque_B = -v.drag_angular_N_m_s.cwiseProduct(w_B);
  return out;
}

PointContact hunt_crossley(const WallParams& wall, const Vec3& n, const Vec3& p_W, const Vec3& v_W,
                           double m_eff, double h) {
  PointContact c;
  const double signed_distance = n.dot(p_W - wall.point_W_m);
  if (signed_distance >= 0.0) return c;
  c.in_contact = true;
  c.penetration_m = -signed_distance;
  const double delta_dot = -n.dot(v_W);
  const double delta_n = wall.exponent == 1.0 ? c.penetration_m : std::pow(c.penetration_m, wall.exponent);
  // Hunt–Crossley: k δ^n + λ δ^n δ̇, never pulling.
  c.normal_force_N = std::max(0.0, delta_n * (wall.stiffness_N_per_m + wall.damping_N_s_per_m2 * delta_dot));
  Vec3 force = c.normal_force_N * n;
  const Vec3 v_t = v_W - n.dot(v_W) * n;
  const double slip2 = v_t.squaredNorm();
  if (slip2 > 0.0) {
    const double mu_fn = wall.friction_mu * c.normal_force_N;
    const double v_eps = std::max(wall.friction_slip_m_s, 2.0 * mu_fn * h / m_eff);
    force -= (mu_fn / std::sqrt(slip2 + v_eps * v_eps)) * v_t + wall.friction_viscous_N_s_m * v_t;
  }
  c.force_W = force;
  return c;
}

Vec3 push_force(const PushParams& p, int64_t t_us) {
  const int64_t tau_us = t_us - p.start_us;
  if (tau_us < 0) return Vec3::Zero();
  switch (p.profile) {
    case PushProfile::kStep:
      if (p.duration_us > 0 && tau_us >= p.duration_us) return Vec3::Zero();
      return p.magnitude_N * p.direction;
    case PushProfile::kRamp: {
      if (p.duration_us > 0 && tau_us >= p.duration_us) return Vec3::Zero();
      const double s =
          tau_us >= p.ramp_us ? 1.0 : static_cast<double>(tau_us) / static_cast<double>(p.ramp_us);
      return (p.magnitude_N * s) * p.direction;
    }
    case PushProfile::kHalfSine: {
      if (tau_us > p.duration_us) return Vec3::Zero();
      const double phase =
          std::numbers::pi * static_cast<double>(tau_us) / static_cast<double>(p.duration_us);
      return (p.magnitude_N * std::sin(phase)) * p.direction;
    }
    case PushProfile::kSamples: {
      const auto& s = p.samples;
      if (s.empty() || tau_us < s.front().t_us || tau_us > s.back().t_us) return Vec3::Zero();
      // First sample with t > τ (binary search; the table is strictly increasing).
      const auto it = std::upper_bound(s.begin(), s.end(), tau_us,
                                       [](int64_t t, const PushSample& x) { return t < x.t_us; });
      if (it == s.end()) return s.back().force_N;
      const PushSample& b = *it;
      const PushSample& a = *(it - 1);
      const double f = static_cast<double>(tau_us - a.t_us) / static_cast<double>(b.t_us - a.t_us);
      return a.force_N + f * (b.force_N - a.force_N);
    }
  }
  return Vec3::Zero();
}

double min_effective_mass(double mass, const Vec3& inertia, const Vec3& r) {
  Eigen::Matrix3d rx;
  rx << 0.0, -r.z(), r.y(), r.z(), 0.0, -r.x(), -r.y(), r.x(), 0.0;
  const Eigen::Matrix3d j_inv = inertia.cwiseInverse().asDiagonal();
  const Eigen::Matrix3d w = Eigen::Matrix3d::Identity() / mass - rx * j_inv * rx;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(w, Eigen::EigenvaluesOnly);
  return 1.0 / eig.eigenvalues().maxCoeff();
}

Eigen::Quaterniond quat_exp(const Vec3& theta) {
  const double angle = theta.norm();
  // sin(a/2)/a: its Taylor series below 1e-4 rad (error < 1e-18), exact formula above.
  const double k = angle < 1e-4 ? 0.5 - angle * angle / 48.0 : std::sin(0.5 * angle) / angle;
  const double w = angle < 1e-4 ? 1.0 - angle * angle / 8.0 : std::cos(0.5 * angle);
  return Eigen::Quaterniond(w, k * theta.x(), k * theta.y(), k * theta.z());
}

}  // namespace hil::plant::detail
