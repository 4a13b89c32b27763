// The attitude loop's integral term against a constant disturbance moment, on the rotational rigid
// body J ω̇ = M + M_d − ω × J ω written here (not the plant). Closed forms: with PD only the steady
// error satisfies K_R sin θ = M_d; with the integral it vanishes; past the integral's bound the
// rest is again PD: K_R sin θ = M_d − M_I,max.
#include <gtest/gtest.h>

#include <cmath>

#include "hil/control/attitude_control.hpp"

using namespace hil::control;

namespace {

/// Steady pitch angle [rad] after 20 s of the loop holding level attitude against M_d about y_B.
double steady_pitch(const AttitudeControlParams& p, double m_d) {
  AttitudeControl att(p);
  const Vec3 J = p.inertia_kg_m2;
  Quat q = Quat::Identity();
  Vec3 w = Vec3::Zero();
  const double dt = 0.002;
  for (int k = 0; k < 10000; ++k) {
    const Vec3 M = att.moments(q, w, Quat::Identity(), dt, true);
    // 10 substeps of semi-implicit Euler on the body, the controller held (zero-order hold).
    for (int s = 0; s < 10; ++s) {
      const double h = dt / 10;
      const Vec3 Jw = J.cwiseProduct(w);
      w += h * (M + Vec3(0, m_d, 0) - w.cross(Jw)).cwiseQuotient(J);
      const Quat dq(Eigen::AngleAxisd(w.norm() * h, w.norm() > 0 ? Vec3(w.normalized()) : Vec3::UnitX()));
      q = (q * dq).normalized();
    }
  }
  EXPECT_LT(w.norm(), 1e-6);
  return 2.0 * std::asin(q.y()) * (q.w() < 0 ? -1.0 : 1.0);
}

}  // namespace

TEST(AttitudeIntegral, PdAloneLeavesTheClosedFormSteadyError) {
  AttitudeControlParams p;
  p.integral_gain_1_s = 0.0;
  const double m_d = 0.1;  // N·m, like a 2 N contact force 5 cm off the centre of mass
  const double k_R = p.inertia_kg_m2.y() * p.omega_n_roll_pitch_rad_s * p.omega_n_roll_pitch_rad_s;
  EXPECT_NEAR(std::sin(steady_pitch(p, m_d)), m_d / k_R, 1e-6);
}

TEST(AttitudeIntegral, IntegralRemovesTheSteadyError) {
  AttitudeControlParams p;  // k_i = 4 /s, limits (0.8, 0.8, 0.13) N·m
  EXPECT_NEAR(steady_pitch(p, 0.1), 0.0, 1e-6);
}

TEST(AttitudeIntegral, BoundedIntegralLeavesTheRest) {
  AttitudeControlParams p;
  p.integral_limit_N_m = Vec3::Constant(0.05);
  const double k_R = p.inertia_kg_m2.y() * p.omega_n_roll_pitch_rad_s * p.omega_n_roll_pitch_rad_s;
  EXPECT_NEAR(std::sin(steady_pitch(p, 0.1)), (0.1 - 0.05) / k_R, 1e-6);
}

TEST(AttitudeIntegral, HeldWhenNotIntegratingAndReset) {
  AttitudeControl att{AttitudeControlParams{}};
  const Quat tilted(Eigen::AngleAxisd(0.1, Vec3::UnitY()));
  (void)att.moments(tilted, Vec3::Zero(), Quat::Identity(), 0.002, false);
  EXPECT_EQ(att.integral_moment(), Vec3::Zero());
  (void)att.moments(tilted, Vec3::Zero(), Quat::Identity(), 0.002, true);
  EXPECT_NE(att.integral_moment().y(), 0.0);
  att.reset_integral();
  EXPECT_EQ(att.integral_moment(), Vec3::Zero());
}

TEST(AttitudeIntegral, RouthBoundIsChecked) {
  AttitudeControlParams p;
  p.integral_gain_1_s = 2.0 * p.zeta * p.omega_n_yaw_rad_s;  // at the bound: not asymptotically stable
  EXPECT_THROW(AttitudeControl{p}, std::invalid_argument);
}
