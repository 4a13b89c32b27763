// Eq. 16: solving for (f, φ, θ) and re-applying the printed left-hand side gives back u; the
// attitude that flies realises the same thrust vector (the physics of eq. 14), with the commanded yaw.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "hil/control/thrust_attitude.hpp"

using namespace hil::control;

namespace {

ThrustAttitudeParams params() {
  ThrustAttitudeParams p;
  p.mass_kg = 1.6;
  p.gravity_m_s2 = 9.80665;
  p.thrust_min_N = 0.0;
  p.thrust_max_N = 1e6;  // no clamp in the identity tests
  p.tilt_max_rad = 1.5;
  p.singular_thrust_N = 1e-6;
  return p;
}

// Eq. 16's left-hand side, written here from the paper: f [S_θ, −S_φ C_θ, −C_φ C_θ]ᵀ.
Vec3 eq16_lhs(double f, double phi, double theta) {
  return f * Vec3(std::sin(theta), -std::sin(phi) * std::cos(theta), -std::cos(phi) * std::cos(theta));
}

}  // namespace

TEST(ThrustAttitude, Eq16InvertedAndReappliedGivesBackU) {
  const ThrustAttitudeMap map(params());
  const double mg = 1.6 * 9.80665;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> d(-8.0, 8.0);
  for (int k = 0; k < 1000; ++k) {
    const Vec3 u(d(rng), d(rng), d(rng));
    const ThrustAttitude ta = map.solve(u, 0.3);
    ASSERT_EQ(ta.flags, 0) << "u = " << u.transpose();
    const Vec3 back = eq16_lhs(ta.thrust_N, ta.phi_rad, ta.theta_rad) + mg * Vec3::UnitZ();
    EXPECT_NEAR((back - u).norm(), 0.0, 1e-12) << "u = " << u.transpose();
  }
}

TEST(ThrustAttitude, AttitudeRealisesTheThrustVectorAndYaw) {
  const ThrustAttitudeMap map(params());
  const double mg = 1.6 * 9.80665;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> d(-8.0, 8.0), yaw(-3.1, 3.1);
  for (int k = 0; k < 1000; ++k) {
    const Vec3 u(d(rng), d(rng), d(rng));
    const double psi = yaw(rng);
    const ThrustAttitude ta = map.solve(u, psi);
    const Mat3 R = ta.q_WB_des.toRotationMatrix();
    // Eq. 14: the thrust force is f R [0, 0, −1]ᵀ; with m g ẑ it must give u.
    const Vec3 force = ta.thrust_N * (R * Vec3(0, 0, -1)) + mg * Vec3::UnitZ();
    EXPECT_NEAR((force - u).norm(), 0.0, 1e-12);
    EXPECT_NEAR(std::remainder(std::atan2(R(1, 0), R(0, 0)) - psi, 2 * M_PI), 0.0, 1e-9);
    EXPECT_NEAR((ta.u_applied_W - u).norm(), 0.0, 1e-12);
  }
}

TEST(ThrustAttitude, SmallAngleSignsFollowTheNedPhysics) {
  // Pushing north (u_x > 0) needs the thrust tilted north: nose down, i.e. a negative right-handed
  // pitch; eq. 16 reports θ > 0 (the paper's sign, see the header).
  const ThrustAttitudeMap map(params());
  const ThrustAttitude ta = map.solve(Vec3(1.0, 0, 0), 0.0);
  const Mat3 R = ta.q_WB_des.toRotationMatrix();
  const double pitch = std::asin(-R(2, 0));
  EXPECT_LT(pitch, 0.0);
  EXPECT_GT(ta.theta_rad, 0.0);
  EXPECT_NEAR(ta.theta_rad, -pitch, 1e-12);
}

TEST(ThrustAttitude, RejectsTheSingularCase) {
  ThrustAttitudeParams p = params();
  p.thrust_min_N = 0.2;
  p.singular_thrust_N = 1e-3;
  const ThrustAttitudeMap map(p);
  const double mg = 1.6 * 9.80665;
  const ThrustAttitude ta = map.solve(Vec3(0, 0, mg + 1e-4), 0.5);  // u − m g ẑ ≈ 0: free fall
  EXPECT_TRUE(ta.flags & thrust_flags::kSingular);
  EXPECT_DOUBLE_EQ(ta.thrust_N, 0.2);
  const Mat3 R = ta.q_WB_des.toRotationMatrix();
  EXPECT_NEAR(R(2, 2), 1.0, 1e-12);  // level
  const ThrustAttitude nan = map.solve(Vec3(NAN, 0, 0), 0.0);
  EXPECT_TRUE(nan.flags & thrust_flags::kNonFinite);
  EXPECT_TRUE(std::isfinite(nan.thrust_N));
}

TEST(ThrustAttitude, TiltLimitKeepsTheVerticalPart) {
  ThrustAttitudeParams p = params();
  p.tilt_max_rad = 0.5;
  const ThrustAttitudeMap map(p);
  const double mg = 1.6 * 9.80665;
  const ThrustAttitude ta = map.solve(Vec3(30, 0, 0), 0.0);
  EXPECT_TRUE(ta.flags & thrust_flags::kTiltLimited);
  const Vec3 w = ta.u_applied_W - mg * Vec3::UnitZ();
  EXPECT_NEAR(w.z(), -mg, 1e-12);
  EXPECT_NEAR(std::atan2(std::hypot(w.x(), w.y()), -w.z()), 0.5, 1e-12);
}
