// Determinism: the same world and seed give bit-identical truth and samples; another seed gives another
// noise stream over the same physics.
#include <gtest/gtest.h>

#include <bit>
#include <cstring>
#include <vector>

#include "plant_test_util.hpp"

namespace hil::plant {
namespace {

World busy_world(uint64_t seed) {
  World w;  // all defaults: noise on, drag on
  w.seed = seed;
  const double omega = std::sqrt(1.6 * hil::preset::kGravity_m_s2 / (4.0 * w.vehicle.k_f_N_per_rad2_s2));
  w.initial.rotor_speed_rad_s = {omega, omega, omega, omega};
  WallParams wall;
  wall.point_W_m = Vec3(0.45, 0.0, 0.0);
  wall.ft_sensor = FtSensorParams{};
  w.walls.push_back(wall);
  w.hand_ft = HandFtParams{};
  PushParams push;
  push.profile = PushProfile::kHalfSine;
  push.start_us = 100000;
  push.duration_us = 600000;
  push.magnitude_N = 3.0;
  push.point_B_m = Vec3(-0.1, 0.05, 0.0);
  w.pushes.push_back(push);
  return w;
}

// Everything a run produces, as raw bytes, one record per step.
void append_bytes(std::vector<unsigned char>* out, const void* p, size_t n) {
  const auto* b = static_cast<const unsigned char*>(p);
  out->insert(out->end(), b, b + n);
}
void record(const Plant& p, std::vector<unsigned char>* truth, std::vector<unsigned char>* samples) {
  const GroundTruth& g = p.truth();
  append_bytes(truth, g.p_WB_W_m.data(), sizeof(double) * 3);
  append_bytes(truth, g.q_WB.coeffs().data(), sizeof(double) * 4);
  append_bytes(truth, g.v_WB_W_m_s.data(), sizeof(double) * 3);
  append_bytes(truth, g.w_WB_B_rad_s.data(), sizeof(double) * 3);
  append_bytes(truth, g.rotor_speed_rad_s.data(), sizeof(double) * 4);
  append_bytes(truth, g.contact_force_W_N.data(), sizeof(double) * 3);
  append_bytes(truth, &g.penetration_m, sizeof(double));
  const Samples& s = p.samples();
  if (s.imu_due) {
    append_bytes(samples, s.imu.gyro_B_rad_s.data(), sizeof(double) * 3);
    append_bytes(samples, s.imu.accel_B_m_s2.data(), sizeof(double) * 3);
  }
  if (s.mocap_due) {
    append_bytes(samples, s.mocap.p_WB_W_m.data(), sizeof(double) * 3);
    append_bytes(samples, s.mocap.q_WB.coeffs().data(), sizeof(double) * 4);
  }
  if (s.wall_ft_due[0]) append_bytes(samples, s.wall_ft[0].force_N.data(), sizeof(double) * 3);
  if (s.hand_ft_due) append_bytes(samples, s.hand_ft.force_N.data(), sizeof(double) * 3);
  for (int i = 0; i < kNumRotors; ++i) {
    if (s.esc_status_due[i]) append_bytes(samples, &s.esc_status[i].current_A, sizeof(float));
  }
}

void run(uint64_t seed, std::vector<unsigned char>* truth, std::vector<unsigned char>* samples) {
  Plant p(busy_world(seed));
  record(p, truth, samples);
  for (int k = 0; k < 3000; ++k) {
    // A scripted command stream: a little pitch-forward so that the probe reaches the wall.
    const int32_t base = 6622;
    const int32_t d = k < 400 ? 60 : 0;
    if (p.time_us() % 2000 == 0) p.set_esc_commands({base - d, base, base + d, base}, p.time_us() + 300);
    ASSERT_EQ(p.step(), StepStatus::kOk);
    record(p, truth, samples);
  }
}

TEST(PlantDeterminism, SameSeedIsBitIdenticalAnotherSeedChangesOnlyTheNoise) {
  std::vector<unsigned char> t1, s1, t2, s2, t3, s3;
  run(42, &t1, &s1);
  run(42, &t2, &s2);
  run(43, &t3, &s3);
  ASSERT_EQ(t1.size(), t2.size());
  EXPECT_TRUE(t1 == t2);
  EXPECT_TRUE(s1 == s2);
  // Noise never feeds the physics: the truth is the same for any seed; the readings are not.
  EXPECT_TRUE(t1 == t3);
  ASSERT_EQ(s1.size(), s3.size());
  EXPECT_FALSE(s1 == s3);
}

TEST(PlantDeterminism, TheRunTouchesTheWall) {
  Plant p(busy_world(1));
  bool touched = false;
  for (int k = 0; k < 3000 && !touched; ++k) {
    const int32_t d = k < 400 ? 60 : 0;
    if (p.time_us() % 2000 == 0) p.set_esc_commands({6622 - d, 6622, 6622 + d, 6622}, p.time_us() + 300);
    p.step();
    touched = p.truth().walls[0].in_contact;
  }
  EXPECT_TRUE(touched);  // so the determinism test above covers contact, too
}

}  // namespace
}  // namespace hil::plant
