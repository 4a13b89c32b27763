// The plant never allocates in step(): global operator new is counted while a busy plant steps
// (contact, pushes, every sensor, ESC commands). That includes Simbody: its general
// realize(Stage::Acceleration) allocates two nu-sized temporaries per call
// (SimbodyMatterSubsystemRep::calcTreeForwardDynamicsOperator; calcAccelerationIgnoringConstraints
// allocates 7, multiplyByMInv 6), so the free body's forward dynamics use Stage::Velocity, the
// articulated-body inertia and the centrifugal force of the body, and a fixed-size 6x6 solve
// (simbody_body.cpp), which allocates nothing; the test checks that route against Newton-Euler
// written here. Its own binary, since it replaces operator new for the whole program.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <random>

#include "../common/counting_new.hpp"
#include "hil/plant/plant.hpp"
#include "simbody_body.hpp"

using hil::test::g_allocations;

namespace hil::plant {
namespace {

// Allocations per call of the bare Simbody realisation.
long realisation_allocations() {
  detail::SimbodyFreeBody body(1.6, Vec3(0.016, 0.016, 0.032));
  detail::RigidBodyState x;
  detail::Wrench f;
  body.accelerations(x, f);
  const long before = g_allocations.load();
  for (int k = 0; k < 100; ++k) {
    x.p_WB_W.x() = 1e-3 * k;
    body.accelerations(x, f);
  }
  return (g_allocations.load() - before) / 100;
}

TEST(PlantNoAlloc, SimbodyRealisationAllocatesNothing) {
  EXPECT_EQ(realisation_allocations(), 0);
}

// The route against the Newton-Euler equations of a rigid body about its centre of mass, in W:
// m a = F, J_W alpha = tau - w x (J_W w), J_W = R J_B R^T.
TEST(PlantNoAlloc, FreeBodyRouteIsNewtonEuler) {
  const double m = 1.6;
  const Vec3 J(0.016, 0.02, 0.032);
  detail::SimbodyFreeBody body(m, J);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> d(-3.0, 3.0);
  for (int k = 0; k < 200; ++k) {
    detail::RigidBodyState x;
    x.q_WB = Eigen::Quaterniond(d(rng), d(rng), d(rng), d(rng)).normalized();
    x.p_WB_W = Vec3(d(rng), d(rng), d(rng));
    x.w_WB_W = Vec3(d(rng), d(rng), d(rng));
    x.v_WB_W = Vec3(d(rng), d(rng), d(rng));
    detail::Wrench f;
    f.torque_W = Vec3(d(rng), d(rng), d(rng)) * 0.1;
    f.force_W = Vec3(d(rng), d(rng), d(rng)) * 10.0;
    const detail::RigidBodyAccel a = body.accelerations(x, f);
    const Eigen::Matrix3d R = x.q_WB.toRotationMatrix();
    const Eigen::Matrix3d J_W = R * J.asDiagonal() * R.transpose();
    const Vec3 alpha = J_W.ldlt().solve(f.torque_W - x.w_WB_W.cross(J_W * x.w_WB_W));
    EXPECT_LT((a.a_W - f.force_W / m).norm(), 1e-12 * (1.0 + a.a_W.norm())) << k;
    EXPECT_LT((a.alpha_W - alpha).norm(), 1e-10 * (1.0 + alpha.norm())) << k;
  }
}

TEST(PlantNoAlloc, StepAllocatesNothing) {
  World w;
  const double omega = std::sqrt(1.6 * hil::preset::kGravity_m_s2 / (4.0 * w.vehicle.k_f_N_per_rad2_s2));
  w.initial.rotor_speed_rad_s = {omega, omega, omega, omega};
  WallParams wall;
  wall.point_W_m = Vec3(0.40, 0.0, -1.0);
  wall.ft_sensor = FtSensorParams{};
  w.walls.push_back(wall);
  w.hand_ft = HandFtParams{};
  PushParams push;
  push.magnitude_N = 5.0;
  push.point_B_m = Vec3(0.4, 0.0, 0.0);
  w.pushes.push_back(push);
  PushParams samples;
  samples.profile = PushProfile::kSamples;
  samples.samples = {{0, Vec3::Zero()}, {500000, Vec3(0.0, 1.0, 0.0)}, {1000000, Vec3::Zero()}};
  w.pushes.push_back(samples);
  Plant p(w);
  p.step();  // the first realisation may size Simbody's caches
  const long before = g_allocations.load();
  for (int k = 0; k < 2000; ++k) {
    if (p.time_us() % 2000 == 0) p.set_esc_commands({6622, 6622, 6622, 6622}, p.time_us() + 300);
    ASSERT_EQ(p.step(), StepStatus::kOk);
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_TRUE(p.truth().walls[0].in_contact);
  EXPECT_GT(g_allocations.load(), 0);  // the counter works: construction allocated
}

}  // namespace
}  // namespace hil::plant
