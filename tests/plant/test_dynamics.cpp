// Rigid-body dynamics of the plant against closed forms: free fall, hover, rotor geometry, the
// gyroscopic terms (Euler's equations and the rotors' angular momentum), torque-free rotation.
#include <gtest/gtest.h>

#include "plant_test_util.hpp"

namespace hil::plant {
namespace {

using test::quiet_world;

TEST(PlantDynamics, FreeFallMatchesHalfGTSquared) {
  World w = quiet_world();
  w.initial.p_WB_W_m = Vec3(1.0, -2.0, -100.0);
  Plant p(w);
  test::run_steps(p, 1000);
  ASSERT_EQ(p.time_us(), 1000000);
  const double t = 1.0;
  const double g = hil::preset::kGravity_m_s2;
  const GroundTruth& s = p.truth();
  EXPECT_NEAR(s.p_WB_W_m.z() - (-100.0), 0.5 * g * t * t, 1e-6);
  EXPECT_NEAR(s.p_WB_W_m.x(), 1.0, 1e-12);
  EXPECT_NEAR(s.p_WB_W_m.y(), -2.0, 1e-12);
  EXPECT_NEAR(s.v_WB_W_m_s.z(), g * t, 1e-9);
  EXPECT_NEAR(s.a_WB_W_m_s2.z(), g, 1e-12);
}

TEST(PlantDynamics, HoverCommandHoldsPositionFor10s) {
  World w = quiet_world();
  // An integer ESC command cannot hit k_f ω² = m g / 4 exactly for the preset mass, so the mass is
  // chosen for the command: ω = ω_max c / 8191, m = 4 k_f ω² / g.
  const int32_t c = 6622;
  const double omega = w.vehicle.omega_max_rad_s * c / 8191.0;
  w.vehicle.mass_kg = 4.0 * w.vehicle.k_f_N_per_rad2_s2 * omega * omega / w.gravity_m_s2;
  w.initial.rotor_speed_rad_s = {omega, omega, omega, omega};
  w.esc.timeout_us = 200000;
  const Vec3 p0(0.3, -0.2, -1.5);
  w.initial.p_WB_W_m = p0;
  Plant p(w);
  double worst = 0.0;
  while (p.time_us() < 10000000) {
    if (p.time_us() % 2000 == 0) {
      ASSERT_EQ(p.set_esc_commands({c, c, c, c}, p.time_us()), CommandStatus::kAccepted);
    }
    ASSERT_EQ(p.step(), StepStatus::kOk);
    worst = std::max(worst, (p.truth().p_WB_W_m - p0).norm());
  }
  EXPECT_LT(worst, 1e-3);
  EXPECT_LT(p.truth().q_WB.angularDistance(Eigen::Quaterniond::Identity()), 1e-9);
  EXPECT_EQ(p.counters().esc_timeouts[0], 0u);
}

// Angular acceleration at t = 0 from a rotor-speed pattern, body at rest: J α = Σ r_i × (−k_f ω_i² ẑ)
// + Σ s_i k_m ω_i² ẑ, written out for the "+" layout.
TEST(PlantDynamics, RotorGeometryGivesRollPitchYawTorques) {
  World w = quiet_world();
  w.initial.rotor_speed_rad_s = {500.0, 600.0, 450.0, 700.0};
  Plant p(w);
  const VehicleParams& v = w.vehicle;
  const double L = 0.21;
  std::array<double, 4> T{};
  for (int i = 0; i < 4; ++i) T[i] = v.k_f_N_per_rad2_s2 * std::pow(w.initial.rotor_speed_rad_s[i], 2);
  const double km = 0.016 * v.k_f_N_per_rad2_s2;
  // Rotor 1 (right, +y) lifts the right side: negative roll; rotor 0 (front) positive pitch.
  const double Mx = -L * T[1] + L * T[3];
  const double My = L * T[0] - L * T[2];
  double Mz = 0.0;
  const int s[4] = {1, -1, 1, -1};
  for (int i = 0; i < 4; ++i) Mz += s[i] * km * std::pow(w.initial.rotor_speed_rad_s[i], 2);
  const Vec3 alpha = p.truth().alpha_WB_B_rad_s2;
  EXPECT_NEAR(alpha.x(), Mx / 0.016, 1e-9);
  EXPECT_NEAR(alpha.y(), My / 0.016, 1e-9);
  EXPECT_NEAR(alpha.z(), Mz / 0.032, 1e-9);
  const double thrust = T[0] + T[1] + T[2] + T[3];
  EXPECT_NEAR(p.truth().a_WB_W_m_s2.z(), hil::preset::kGravity_m_s2 - thrust / 1.6, 1e-9);
}

// Euler's equations with the rotors' gyroscopic torque: J ω̇ = −ω × Jω + J_r (Σ s_i ω_i)(ω × ẑ) + M_rotors.
TEST(PlantDynamics, GyroscopicTermsMatchEulerEquations) {
  World w = quiet_world();
  w.vehicle.inertia_diag_kg_m2 = Vec3(0.016, 0.020, 0.032);
  w.vehicle.rotor_inertia_kg_m2 = 1e-4;
  w.initial.w_WB_B_rad_s = Vec3(1.0, -2.0, 3.0);
  // Equal speeds on each diagonal pair: no roll/pitch torque, but Σ s_i ω_i = 2·(600 − 400) ≠ 0.
  w.initial.rotor_speed_rad_s = {600.0, 400.0, 600.0, 400.0};
  w.initial.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Vec3(1.0, 2.0, -0.5).normalized()));
  Plant p(w);
  const Vec3 J = w.vehicle.inertia_diag_kg_m2;
  const Vec3 om = w.initial.w_WB_B_rad_s;
  const Vec3 Jw = J.cwiseProduct(om);
  const double spin_sum = 600.0 - 400.0 + 600.0 - 400.0;
  const double km = 0.016 * w.vehicle.k_f_N_per_rad2_s2;
  const Vec3 yaw(0.0, 0.0, km * (600.0 * 600.0 - 400.0 * 400.0) * 2.0);
  const Vec3 gyro = 1e-4 * spin_sum * Vec3(om.y(), -om.x(), 0.0);  // ω × ẑ = (ω_y, −ω_x, 0)
  const Vec3 expected = (-om.cross(Jw) + gyro + yaw).cwiseQuotient(J);
  EXPECT_LT((p.truth().alpha_WB_B_rad_s2 - expected).norm(), 1e-9 * expected.norm());
}

// Torque-free rotation of an asymmetric body: kinetic energy and the world angular momentum are
// invariants; the integrator keeps them over 10 s of a fast tumble.
TEST(PlantDynamics, TorqueFreeRotationConservesEnergyAndMomentum) {
  World w = quiet_world();
  w.gravity_m_s2 = 0.0;
  w.vehicle.inertia_diag_kg_m2 = Vec3(0.016, 0.020, 0.032);
  w.initial.w_WB_B_rad_s = Vec3(0.3, 2.0, 0.4);  // near the unstable intermediate axis: tumbles
  Plant p(w);
  const Vec3 J = w.vehicle.inertia_diag_kg_m2;
  auto energy = [&](const GroundTruth& s) {
    return 0.5 * s.w_WB_B_rad_s.dot(J.cwiseProduct(s.w_WB_B_rad_s));
  };
  auto momentum = [&](const GroundTruth& s) { return Vec3(s.q_WB * J.cwiseProduct(s.w_WB_B_rad_s)); };
  const double e0 = energy(p.truth());
  const Vec3 h0 = momentum(p.truth());
  test::run_steps(p, 10000);
  // Measured: 2.5e-7 and 5.4e-7 after 10 s; bounds 20 times that.
  EXPECT_NEAR(energy(p.truth()) / e0, 1.0, 5e-6);
  EXPECT_LT((momentum(p.truth()) - h0).norm() / h0.norm(), 1e-5);
  // The tumble really happened: ω_B has moved far from its initial value.
  EXPECT_GT((p.truth().w_WB_B_rad_s - w.initial.w_WB_B_rad_s).norm(), 0.5);
}

// Constant yaw rate of an axisymmetric body: the attitude is an exact rotation about z.
TEST(PlantDynamics, ConstantYawRateIntegratesTheQuaternion) {
  World w = quiet_world();
  w.gravity_m_s2 = 0.0;
  w.initial.w_WB_B_rad_s = Vec3(0.0, 0.0, 1.3);
  Plant p(w);
  test::run_steps(p, 2000);
  const Eigen::Quaterniond expected(Eigen::AngleAxisd(1.3 * 2.0, Vec3::UnitZ()));
  EXPECT_LT(p.truth().q_WB.angularDistance(expected), 1e-10);
  EXPECT_NEAR(p.truth().q_WB.norm(), 1.0, 1e-14);
}

TEST(PlantDynamics, DragOpposesVelocity) {
  World w = test::quiet_world();
  w.gravity_m_s2 = 0.0;
  w.vehicle.drag_linear_N_s_m = Vec3(0.2, 0.3, 0.1);
  w.vehicle.drag_quadratic_N_s2_m2 = Vec3(0.03, 0.04, 0.06);
  w.initial.v_WB_W_m_s = Vec3(2.0, -1.0, 0.5);
  Plant p(w);
  const Vec3 v = w.initial.v_WB_W_m_s;
  Vec3 f;
  for (int j = 0; j < 3; ++j) {
    f[j] =
        -w.vehicle.drag_linear_N_s_m[j] * v[j] - w.vehicle.drag_quadratic_N_s2_m2[j] * std::abs(v[j]) * v[j];
  }
  EXPECT_LT((p.truth().a_WB_W_m_s2 - f / 1.6).norm(), 1e-12);
}

}  // namespace
}  // namespace hil::plant
