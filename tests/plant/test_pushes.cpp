// Human pushes: each profile against its formula, frames, the point of application, and Newton's
// second law under a constant push.
#include <gtest/gtest.h>

#include <functional>

#include "plant_test_util.hpp"

namespace hil::plant {
namespace {

World push_world(const PushParams& push) {
  World w = test::quiet_world();
  w.gravity_m_s2 = 0.0;
  w.pushes.push_back(push);
  return w;
}

// Runs 1.5 s and compares truth().push_force_W_N with f(t) d̂ at every step (f takes t in µs so that
// the profile's edges are compared exactly).
void expect_profile(const PushParams& push, const std::function<double(int64_t)>& f) {
  Plant p(push_world(push));
  const Vec3 d = push.direction.normalized();
  while (p.time_us() <= 1500000) {
    ASSERT_LT((p.truth().push_force_W_N - f(p.time_us()) * d).norm(), 1e-12)
        << "t = " << p.time_us() << " us";
    p.step();
  }
}

TEST(PlantPush, StepProfile) {
  PushParams push;
  push.profile = PushProfile::kStep;
  push.start_us = 200000;
  push.duration_us = 500000;
  push.magnitude_N = 4.0;
  push.direction = Vec3(1.0, 2.0, 0.0);
  expect_profile(push, [](int64_t t) { return t >= 200000 && t < 700000 ? 4.0 : 0.0; });
}

TEST(PlantPush, RampProfile) {
  PushParams push;
  push.profile = PushProfile::kRamp;
  push.start_us = 100000;
  push.ramp_us = 400000;
  push.duration_us = 1000000;
  push.magnitude_N = -3.0;
  expect_profile(push, [](int64_t t) {
    if (t < 100000 || t >= 1100000) return 0.0;
    return -3.0 * std::min((t - 100000) / 400000.0, 1.0);
  });
}

TEST(PlantPush, HalfSineProfile) {
  PushParams push;
  push.profile = PushProfile::kHalfSine;
  push.start_us = 300000;
  push.duration_us = 800000;
  push.magnitude_N = 6.0;
  push.direction = Vec3(0.0, 0.0, -1.0);
  expect_profile(push, [](int64_t t) {
    if (t < 300000 || t > 1100000) return 0.0;
    return 6.0 * std::sin(std::numbers::pi * (t - 300000) / 800000.0);
  });
}

TEST(PlantPush, SampledProfileInterpolatesLinearly) {
  PushParams push;
  push.profile = PushProfile::kSamples;
  push.start_us = 100000;
  push.samples = {{0, Vec3(0.0, 0.0, 0.0)},
                  {250000, Vec3(5.0, 0.0, 0.0)},
                  {600000, Vec3(5.0, -2.0, 0.0)},
                  {900000, Vec3(0.0, 0.0, 0.0)}};
  Plant p(push_world(push));
  // Piecewise linear through (0.1, 0), (0.35, 5 x̂), (0.7, 5 x̂ − 2 ŷ), (1.0, 0); zero outside.
  auto expected = [](int64_t t_us) -> Vec3 {
    if (t_us < 100000 || t_us > 1000000) return Vec3::Zero();
    const double t = t_us * 1e-6;
    if (t_us <= 350000) return Vec3(5.0 * (t - 0.1) / 0.25, 0.0, 0.0);
    if (t_us <= 700000) return Vec3(5.0, -2.0 * (t - 0.35) / 0.35, 0.0);
    const double s = (t - 0.7) / 0.3;
    return Vec3(5.0 * (1.0 - s), -2.0 * (1.0 - s), 0.0);
  };
  while (p.time_us() <= 1200000) {
    ASSERT_LT((p.truth().push_force_W_N - expected(p.time_us())).norm(), 1e-9) << p.time_us();
    p.step();
  }
}

TEST(PlantPush, BodyFramePushTurnsWithTheAirframe) {
  PushParams push;
  push.frame = PushFrame::kBody;
  push.magnitude_N = 2.0;
  push.direction = Vec3(1.0, 0.0, 0.0);
  World w = push_world(push);
  w.initial.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(std::numbers::pi / 2.0, Vec3::UnitZ()));  // yaw 90°
  Plant p(w);
  EXPECT_LT((p.truth().push_force_W_N - Vec3(0.0, 2.0, 0.0)).norm(), 1e-12);  // body x is world y
}

// A push off the CoM: J α = r × F; and it accelerates the CoM by F/m.
TEST(PlantPush, PointOfApplicationGivesTorque) {
  PushParams push;
  push.magnitude_N = 3.0;
  push.direction = Vec3(0.0, 1.0, 0.0);
  push.point_B_m = Vec3(0.4, 0.0, 0.0);
  Plant p(push_world(push));
  // (0.4, 0, 0) × (0, 3, 0) = (0, 0, 1.2)
  EXPECT_NEAR(p.truth().alpha_WB_B_rad_s2.z(), 1.2 / 0.032, 1e-9);
  EXPECT_NEAR(p.truth().alpha_WB_B_rad_s2.x(), 0.0, 1e-12);
  EXPECT_NEAR(p.truth().a_WB_W_m_s2.y(), 3.0 / 1.6, 1e-12);
}

// Newton: a constant 2 N push from rest for 1 s moves the vehicle ½ (F/m) t².
TEST(PlantPush, ConstantPushMovesAsNewtonSays) {
  PushParams push;
  push.magnitude_N = 2.0;
  push.direction = Vec3(1.0, 0.0, 0.0);
  Plant p(push_world(push));
  test::run_steps(p, 1000);
  EXPECT_NEAR(p.truth().p_WB_W_m.x(), 0.5 * (2.0 / 1.6) * 1.0, 1e-9);
  EXPECT_NEAR(p.truth().v_WB_W_m_s.x(), 2.0 / 1.6, 1e-9);
}

}  // namespace
}  // namespace hil::plant
