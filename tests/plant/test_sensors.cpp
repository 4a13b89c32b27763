// Sensors: the IMU's specific force, noise and bias statistics of every sensor, rates, saturation,
// quantisation, the F/T bandwidth, mocap latency.
#include <gtest/gtest.h>

#include <functional>
#include <vector>

#include "plant_test_util.hpp"

namespace hil::plant {
namespace {

struct Stats {
  double mean = 0.0;
  double stddev = 0.0;
};
Stats stats(const std::vector<double>& x) {
  Stats s;
  for (double v : x) s.mean += v;
  s.mean /= static_cast<double>(x.size());
  for (double v : x) s.stddev += (v - s.mean) * (v - s.mean);
  s.stddev = std::sqrt(s.stddev / static_cast<double>(x.size() - 1));
  return s;
}

TEST(PlantImu, SpecificForceIsZeroInFreeFall) {
  World w = test::quiet_world();
  w.initial.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Vec3(1.0, 1.0, 0.0).normalized()));
  Plant p(w);
  test::run_steps(p, 100);
  ASSERT_TRUE(p.samples().imu_due);
  EXPECT_LT(p.samples().imu.accel_B_m_s2.norm(), 1e-12);
}

// At rest (hover, level) the accelerometer reads the reaction to gravity: f = a − g = (0, 0, −g) in
// FRD. Tilted, the same thrust accelerates the vehicle sideways, and the accelerometer still reads
// only the non-gravitational force per mass: thrust/m = g along −z_B.
TEST(PlantImu, SpecificForceInHoverIsMinusGAlongZ) {
  World w = test::quiet_world();
  const double omega = std::sqrt(1.6 * hil::preset::kGravity_m_s2 / (4.0 * w.vehicle.k_f_N_per_rad2_s2));
  w.initial.rotor_speed_rad_s = {omega, omega, omega, omega};
  Plant p(w);
  const Vec3 f = p.samples().imu.accel_B_m_s2;
  EXPECT_NEAR(f.x(), 0.0, 1e-12);
  EXPECT_NEAR(f.y(), 0.0, 1e-12);
  EXPECT_NEAR(f.z(), -hil::preset::kGravity_m_s2, 1e-12);

  World tilted = w;
  const double phi = 0.3;
  tilted.initial.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(phi, Vec3::UnitX()));
  tilted.gravity_m_s2 = hil::preset::kGravity_m_s2;
  Plant q(tilted);
  const Vec3 ft = q.samples().imu.accel_B_m_s2;
  EXPECT_NEAR(ft.x(), 0.0, 1e-12);
  EXPECT_NEAR(ft.y(), 0.0, 1e-12);
  EXPECT_NEAR(ft.z(), -hil::preset::kGravity_m_s2, 1e-12);
  EXPECT_GT(std::abs(q.truth().a_WB_W_m_s2.y()), 1.0);  // it does accelerate sideways
}

TEST(PlantImu, GyroReadsBodyRate) {
  World w = test::quiet_world();
  w.gravity_m_s2 = 0.0;
  w.initial.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(1.0, Vec3(0.2, -1.0, 0.5).normalized()));
  w.initial.w_WB_B_rad_s = Vec3(0.0, 0.0, 0.7);
  Plant p(w);
  test::run_steps(p, 10);
  EXPECT_LT((p.samples().imu.gyro_B_rad_s - Vec3(0.0, 0.0, 0.7)).norm(), 1e-12);
}

TEST(PlantImu, NoiseAndBiasStatistics) {
  World w = test::quiet_world();
  w.gravity_m_s2 = 0.0;  // at rest in empty space: the true readings are zero
  w.imu.gyro_noise_density = 3.3937e-4;
  w.imu.accel_noise_density = 4e-3;
  w.imu.gyro_bias_rad_s = Vec3(0.01, -0.02, 0.005);
  w.imu.accel_bias_m_s2 = Vec3(0.1, -0.2, 0.3);
  Plant p(w);
  std::vector<std::vector<double>> ch(6);
  while (ch[0].size() < 20000) {
    if (p.samples().imu_due) {
      for (int j = 0; j < 3; ++j) {
        ch[j].push_back(p.samples().imu.gyro_B_rad_s[j]);
        ch[3 + j].push_back(p.samples().imu.accel_B_m_s2[j]);
      }
    }
    p.step();
  }
  const double sg = 3.3937e-4 * std::sqrt(500.0);
  const double sa = 4e-3 * std::sqrt(500.0);
  for (int j = 0; j < 3; ++j) {
    const Stats g = stats(ch[j]);
    const Stats a = stats(ch[3 + j]);
    EXPECT_NEAR(g.stddev, sg, 0.05 * sg);
    EXPECT_NEAR(a.stddev, sa, 0.05 * sa);
    EXPECT_NEAR(g.mean, w.imu.gyro_bias_rad_s[j], 0.05 * std::abs(w.imu.gyro_bias_rad_s[j]));
    EXPECT_NEAR(a.mean, w.imu.accel_bias_m_s2[j], 0.05 * std::abs(w.imu.accel_bias_m_s2[j]));
  }
}

TEST(PlantImu, RatesAndSaturation) {
  World w = test::quiet_world();
  w.imu.rate_hz = 250.0;
  w.imu.accel_range_m_s2 = 5.0;
  w.imu.gyro_range_rad_s = 2.0;
  w.initial.w_WB_B_rad_s = Vec3(0.0, 0.0, 3.0);
  const double omega = std::sqrt(1.6 * hil::preset::kGravity_m_s2 / (4.0 * w.vehicle.k_f_N_per_rad2_s2));
  w.initial.rotor_speed_rad_s = {omega, omega, omega, omega};
  Plant p(w);
  for (int k = 0; k < 20; ++k) {
    EXPECT_EQ(p.samples().imu_due, p.time_us() % 4000 == 0);
    if (p.samples().imu_due) {
      EXPECT_EQ(p.samples().imu.accel_B_m_s2.z(), -5.0);
      EXPECT_EQ(p.samples().imu.gyro_B_rad_s.z(), 2.0);
      EXPECT_EQ(p.samples().imu.t_us, p.time_us());
    }
    p.step();
  }
}

TEST(PlantMocap, LatencyAndNoiseStatistics) {
  World w = test::quiet_world();
  w.gravity_m_s2 = 0.0;
  w.initial.v_WB_W_m_s = Vec3(0.5, 0.0, 0.0);  // moving, so a late pose is visibly old
  w.mocap.latency_us = 12500;                  // rounds up to 13 ms
  Plant quiet(w);
  std::vector<std::pair<int64_t, Vec3>> truth;  // (t, p) history
  int delivered = 0;
  while (quiet.time_us() < 1000000) {
    truth.emplace_back(quiet.time_us(), quiet.truth().p_WB_W_m);
    if (quiet.samples().mocap_due) {
      const MocapSample& m = quiet.samples().mocap;
      EXPECT_EQ(m.t_delivered_us, quiet.time_us());
      EXPECT_EQ(m.t_delivered_us - m.t_measured_us, 13000);
      EXPECT_EQ(m.t_measured_us % 10000, 0);
      const auto& then = truth[static_cast<size_t>(m.t_measured_us / 1000)];
      ASSERT_EQ(then.first, m.t_measured_us);
      EXPECT_LT((m.p_WB_W_m - then.second).norm(), 1e-12);
      ++delivered;
    }
    quiet.step();
  }
  EXPECT_EQ(delivered, 99);  // measured at 0 … 980 ms, delivered 13 ms later

  w.initial.v_WB_W_m_s.setZero();
  w.mocap.position_noise_m = 3e-4;
  w.mocap.attitude_noise_rad = 1.7e-3;
  w.mocap.latency_us = 0;
  Plant noisy(w);
  std::vector<std::vector<double>> ch(6);
  while (ch[0].size() < 10000) {
    noisy.step();
    if (!noisy.samples().mocap_due) continue;
    const MocapSample& m = noisy.samples().mocap;
    const Eigen::AngleAxisd err(noisy.truth().q_WB.conjugate() * m.q_WB);
    const Vec3 dtheta = err.angle() * err.axis();
    for (int j = 0; j < 3; ++j) {
      ch[j].push_back(m.p_WB_W_m[j] - noisy.truth().p_WB_W_m[j]);
      ch[3 + j].push_back(dtheta[j]);
    }
  }
  for (int j = 0; j < 3; ++j) {
    EXPECT_NEAR(stats(ch[j]).stddev, 3e-4, 0.05 * 3e-4);
    EXPECT_NEAR(stats(ch[3 + j]).stddev, 1.7e-3, 0.05 * 1.7e-3);
    EXPECT_NEAR(stats(ch[j]).mean, 0.0, 4.0 * 3e-4 / 100.0);
  }
}

// The hand-tool F/T sensor with a push switched on at t0: first-order response with τ = 1/(2π f_c)
// sampled exactly (zero-order hold), then bias, noise, saturation and quantisation.
World hand_world(double push_N, int64_t start_us) {
  World w = test::quiet_world();
  w.gravity_m_s2 = 0.0;
  HandFtParams hand;
  w.hand_ft = hand;
  test::silence_sensors(w);
  PushParams push;
  push.profile = PushProfile::kStep;
  push.start_us = start_us;
  push.magnitude_N = push_N;
  push.direction = Vec3(1.0, 0.0, 0.0);
  w.pushes.push_back(push);
  return w;
}

TEST(PlantFtSensor, BandwidthGivesFirstOrderStepResponse) {
  World w = hand_world(12.0, 100000);
  w.hand_ft->sensor.bandwidth_hz = 30.0;
  w.hand_ft->sensor.rate_hz = 1000.0;
  Plant p(w);
  const double tau = 1.0 / (2.0 * std::numbers::pi * 30.0);
  while (p.time_us() < 400000) {
    p.step();
    ASSERT_TRUE(p.samples().hand_ft_due);
    const double t = (p.time_us() - 100000) * 1e-6;
    const double expected = t <= 0.0 ? 0.0 : 12.0 * (1.0 - std::exp(-t / tau));
    ASSERT_NEAR(p.samples().hand_ft.force_N.x(), expected, 1e-9) << p.time_us();
  }
}

TEST(PlantFtSensor, SaturatesAtRangeAndQuantises) {
  World w = hand_world(0.0, 0);
  w.pushes[0].direction = Vec3(1.0, 0.0, 1.0);
  w.pushes[0].magnitude_N = 400.0 * std::sqrt(2.0);  // 400 N on x and on z: beyond ±80 N and ±240 N
  w.hand_ft->sensor.bandwidth_hz = 0.0;
  Plant p(w);
  test::run_steps(p, 2);  // due every 2 ms at 500 Hz
  ASSERT_TRUE(p.samples().hand_ft_due);
  EXPECT_EQ(p.samples().hand_ft.force_N.x(), 80.0);
  EXPECT_EQ(p.samples().hand_ft.force_N.z(), 240.0);
  EXPECT_EQ(p.samples().hand_ft.force_N.y(), 0.0);

  World q = hand_world(-10.013, 0);
  q.hand_ft->sensor.bandwidth_hz = 0.0;
  q.hand_ft->sensor.resolution = (Vec6() << 0.02, 0.02, 0.04, 0.0005, 0.0005, 0.0005).finished();
  q.hand_ft->sensor.bias = (Vec6() << 0.0, 0.013, 0.0, 0.0012, 0.0, 0.0).finished();
  Plant r(q);
  test::run_steps(r, 2);
  ASSERT_TRUE(r.samples().hand_ft_due);
  EXPECT_NEAR(r.samples().hand_ft.force_N.x(), -10.02, 1e-12);  // nearest multiple of 0.02
  EXPECT_NEAR(r.samples().hand_ft.force_N.y(), 0.02, 1e-12);
  EXPECT_NEAR(r.samples().hand_ft.torque_N_m.x(), 0.001, 1e-12);
}

TEST(PlantFtSensor, NoiseAndBiasStatisticsAndRate) {
  World w = hand_world(0.0, 0);
  FtSensorParams& s = w.hand_ft->sensor;
  s.noise_std = (Vec6() << 0.02, 0.03, 0.04, 0.0005, 0.0006, 0.0007).finished();
  s.bias = (Vec6() << 0.5, -0.4, 1.0, 0.01, -0.02, 0.03).finished();
  s.rate_hz = 500.0;
  Plant p(w);
  std::vector<std::vector<double>> ch(6);
  while (ch[0].size() < 10000) {
    p.step();
    ASSERT_EQ(p.samples().hand_ft_due, p.time_us() % 2000 == 0);
    if (!p.samples().hand_ft_due) continue;
    for (int j = 0; j < 3; ++j) {
      ch[j].push_back(p.samples().hand_ft.force_N[j]);
      ch[3 + j].push_back(p.samples().hand_ft.torque_N_m[j]);
    }
  }
  for (int j = 0; j < 6; ++j) {
    const Stats st = stats(ch[j]);
    EXPECT_NEAR(st.stddev, s.noise_std[j], 0.05 * s.noise_std[j]) << j;
    EXPECT_NEAR(st.mean, s.bias[j], 0.05 * std::abs(s.bias[j])) << j;
  }
}

}  // namespace
}  // namespace hil::plant
