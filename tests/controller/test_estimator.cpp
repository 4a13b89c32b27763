// Estimator: with noise-free IMU and mocap generated here from an analytic trajectory, the estimate
// converges to the truth, also with mocap latency (an uncompensated 30 ms delay at ~0.5 m/s would
// leave ~15 mm of error; the bound below is 1 mm), and a gyro bias is learnt.
#include <gtest/gtest.h>

#include <cmath>
#include <deque>

#include "hil/control/estimator.hpp"

using namespace hil::control;

namespace {

constexpr double kG = 9.80665;

// Truth, written here: position, its second derivative, and an attitude path.
Vec3 p_true(double t) {
  return {1.0 * std::sin(0.5 * t), 0.6 * std::cos(0.7 * t) - 0.6, -1.0 + 0.3 * std::sin(1.1 * t)};
}
Vec3 a_true(double t) {
  return {-0.25 * std::sin(0.5 * t), -0.6 * 0.49 * std::cos(0.7 * t), -0.3 * 1.21 * std::sin(1.1 * t)};
}
Vec3 v_true(double t) {
  return {0.5 * std::cos(0.5 * t), -0.42 * std::sin(0.7 * t), 0.33 * std::cos(1.1 * t)};
}
Quat q_true(double t) {
  return Quat(Eigen::AngleAxisd(0.4 * t, Vec3::UnitZ())) *
         Quat(Eigen::AngleAxisd(0.2 * std::sin(1.3 * t), Vec3::UnitY())) *
         Quat(Eigen::AngleAxisd(0.15 * std::sin(0.9 * t), Vec3::UnitX()));
}
// Body rate from the attitude path by a central difference (error ~1e-11 at h = 1e-5).
Vec3 omega_true(double t) {
  const double h = 1e-5;
  return quat_log(q_true(t - h).conjugate() * q_true(t + h)) / (2 * h);
}
Vec3 specific_force_B(double t) {
  return q_true(t).conjugate() * (a_true(t) - kG * Vec3::UnitZ());
}

struct Result {
  double p_err, v_err, att_err;
  Vec3 bias;
};

Result run(int64_t latency_us, const Vec3& gyro_bias, double duration_s) {
  EstimatorParams ep;
  Estimator est(ep);
  std::deque<std::pair<int64_t, int64_t>> pending;  // (arrival, capture)
  const int64_t imu_dt = 2000, mocap_dt = 10000;
  int64_t next_mocap = 0;
  const int64_t end = static_cast<int64_t>(duration_s * 1e6);
  for (int64_t t = 0; t <= end; t += imu_dt) {
    while (next_mocap <= t) {
      pending.emplace_back(next_mocap + latency_us, next_mocap);
      next_mocap += mocap_dt;
    }
    while (!pending.empty() && pending.front().first <= t) {
      const int64_t tc = pending.front().second;
      pending.pop_front();
      const MocapStatus st = est.fuse_mocap(tc, p_true(tc * 1e-6), q_true(tc * 1e-6));
      // Poses captured before the estimator was initialised (by the first, delayed pose) are older
      // than its history: only those may be rejected.
      if (tc > 2 * latency_us) {
        EXPECT_TRUE(st == MocapStatus::kOk || st == MocapStatus::kDeferred) << "tc = " << tc;
      }
    }
    const double ts = t * 1e-6;
    est.propagate(t, omega_true(ts) + gyro_bias, specific_force_B(ts));
  }
  const double te = end * 1e-6;
  const EstimatorState& s = est.state();
  return {(s.p_WB_W - p_true(te)).norm(), (s.v_WB_W - v_true(te)).norm(),
          quat_log(s.q_WB * q_true(te).conjugate()).norm(), s.gyro_bias_B};
}

}  // namespace

TEST(Estimator, ConvergesWithoutLatency) {
  const Result r = run(0, Vec3::Zero(), 10.0);
  EXPECT_LT(r.p_err, 1e-4);
  EXPECT_LT(r.v_err, 1e-3);
  EXPECT_LT(r.att_err, 1e-4);
}

TEST(Estimator, CompensatesMocapLatency) {
  const Result r = run(30000, Vec3::Zero(), 10.0);
  EXPECT_LT(r.p_err, 1e-3);
  EXPECT_LT(r.v_err, 5e-3);
  EXPECT_LT(r.att_err, 1e-3);
}

TEST(Estimator, LearnsAGyroBias) {
  const Vec3 b(0.01, -0.02, 0.015);
  const Result r = run(20000, b, 40.0);
  EXPECT_LT((r.bias - b).norm(), 1e-3);
  EXPECT_LT(r.att_err, 1e-3);
}

TEST(Estimator, RejectsWithNamedStatuses) {
  Estimator est{EstimatorParams{}};
  EXPECT_EQ(est.propagate(0, Vec3(NAN, 0, 0), Vec3::Zero()), ImuStatus::kNonFinite);
  EXPECT_EQ(est.fuse_mocap(0, Vec3(0, 0, NAN), Quat::Identity()), MocapStatus::kNonFinite);
  EXPECT_EQ(est.fuse_mocap(0, Vec3::Zero(), Quat(2, 0, 0, 0)), MocapStatus::kBadQuaternion);
  EXPECT_FALSE(est.valid());
  EXPECT_EQ(est.fuse_mocap(0, Vec3::Zero(), Quat::Identity()), MocapStatus::kInitialised);
  EXPECT_TRUE(est.valid());
  for (int64_t t = 2000; t <= 400000; t += 2000) est.propagate(t, Vec3::Zero(), Vec3(0, 0, -kG));
  EXPECT_EQ(est.propagate(400000, Vec3::Zero(), Vec3(0, 0, -kG)), ImuStatus::kTimeNotIncreasing);
  EXPECT_EQ(est.fuse_mocap(0, Vec3::Zero(), Quat::Identity()), MocapStatus::kOutOfOrder);
  EXPECT_EQ(est.fuse_mocap(100000, Vec3::Zero(), Quat::Identity()), MocapStatus::kTooOld);  // 300 ms old
  EXPECT_EQ(est.fuse_mocap(390000, Vec3::Zero(), Quat::Identity()), MocapStatus::kOk);
  EXPECT_EQ(est.propagate(500000, Vec3::Zero(), Vec3(0, 0, -kG)),
            ImuStatus::kGapNotIntegrated);  // 100 ms gap
  EXPECT_THROW(Estimator(EstimatorParams{.pos_bandwidth_rad_s = 80.0}), std::invalid_argument);
}
