// Estimator: with noise-free IMU and mocap generated here from an analytic trajectory, the estimate
// converges to the truth, also with mocap latency (an uncompensated 30 ms delay at ~0.5 m/s would
// leave ~15 mm of error; the bound below is 1 mm), a gyro bias and an acceleration bias are learnt,
// and a delayed pose is carried to the present exactly (the last tests).
#include <gtest/gtest.h>

#include <cmath>
#include <deque>
#include <functional>
#include <random>
#include <tuple>
#include <vector>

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
  Vec3 accel_bias;
};

/// accel_bias_W: a bias of the accelerometer, constant in the world frame (as a tilt error of the
/// attitude estimate makes it).
Result run(int64_t latency_us, const Vec3& gyro_bias, double duration_s,
           const Vec3& accel_bias_W = Vec3::Zero(), EstimatorParams ep = EstimatorParams{}) {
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
    est.propagate(t, omega_true(ts) + gyro_bias,
                  specific_force_B(ts) + q_true(ts).conjugate() * accel_bias_W);
  }
  const double te = end * 1e-6;
  const EstimatorState& s = est.state();
  return {(s.p_WB_W - p_true(te)).norm(), (s.v_WB_W - v_true(te)).norm(),
          quat_log(s.q_WB * q_true(te).conjugate()).norm(), s.gyro_bias_B, s.accel_bias_W};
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

TEST(Estimator, LearnsAnAccelerationBias) {
  // g × 2e-4 rad: what a small tilt error of the attitude estimate makes of the specific force.
  const Vec3 b(2e-3, -1.5e-3, 1e-3);
  const Result r = run(10000, Vec3::Zero(), 40.0, b);
  EXPECT_LT((r.accel_bias - b).norm(), 1e-5);
  EXPECT_LT(r.v_err, 1e-4);
  // Without the bias state the velocity estimate is off by about (2 / ω_p) |β| (type 1).
  EstimatorParams plain;
  plain.accel_bias_bandwidth_rad_s = 0.0;
  const Result p = run(10000, Vec3::Zero(), 40.0, b, plain);
  EXPECT_NEAR(p.v_err, 2.0 / plain.pos_bandwidth_rad_s * b.norm(),
              0.2 * 2.0 / plain.pos_bandwidth_rad_s * b.norm());
  EXPECT_EQ(p.accel_bias, Vec3::Zero());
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

// A delayed pose is carried to the present exactly. Two estimators see the same noisy samples:
// one gets every pose 40 ms after its capture (four poses in flight), the other when the IMU sample
// of its capture time comes (a pose captured between samples: at the next one, the deferred path).
// Once both have fused the same poses — captures stop at a cutoff and the run goes on for longer
// than the latency — they must hold the same state, for cutoffs all over the run. And the on-time
// estimator must follow, at every sample, a filter written here from the header's equations (its
// own integration, no history). The run starts 5 cm and 3° off the truth with a gyro bias, so
// that the corrections are large, and has an IMU gap longer than est.max_imu_dt (a restart that
// the re-integration must reproduce).
namespace {

// The filter of estimator.hpp written again: no history, every pose fused at its capture time,
// which must be an IMU sample time.
struct ReferenceFilter {
  EstimatorParams p;
  bool valid = false, have_imu = false;
  int64_t t = 0, last_imu = 0;
  Vec3 pos = Vec3::Zero(), vel = Vec3::Zero(), acc = Vec3::Zero(), bias = Vec3::Zero(), abias = Vec3::Zero();
  Vec3 last_gyro = Vec3::Zero(), last_accel = Vec3::Zero();
  Quat q = Quat::Identity();

  static Quat rot(const Vec3& r) {
    const double a = r.norm();
    return a < 1e-12 ? Quat(1, 0.5 * r.x(), 0.5 * r.y(), 0.5 * r.z()).normalized()
                     : Quat(Eigen::AngleAxisd(a, r / a));
  }
  static Vec3 log(Quat q) {
    if (q.w() < 0) q.coeffs() = -q.coeffs();
    const Eigen::AngleAxisd aa(q);
    return aa.angle() * aa.axis();
  }
  Vec3 g() const { return p.gravity_m_s2 * Vec3::UnitZ(); }
  void imu(int64_t ts, const Vec3& gyro, const Vec3& accel) {
    const bool first = !have_imu;
    const double gap = static_cast<double>(ts - last_imu) * 1e-6;
    const Vec3 g_prev = last_gyro;
    have_imu = true;
    last_imu = ts;
    last_gyro = gyro;
    last_accel = accel;
    if (!valid) return;
    if (first || gap > p.max_imu_dt_s) {  // restart: hold the state
      t = ts;
      acc = q * accel + g();
      return;
    }
    const double dt = static_cast<double>(ts - t) * 1e-6;
    q = (q * rot((0.5 * (g_prev + gyro) - bias) * dt)).normalized();
    const Vec3 a = q * accel + g();
    const Vec3 v0 = vel;
    vel = vel + (0.5 * (acc + a) - abias) * dt;
    pos = pos + 0.5 * (v0 + vel) * dt;
    acc = a;
    t = ts;
  }
  void pose(const Vec3& pm, const Quat& qm) {
    if (!valid) {
      valid = true;
      t = last_imu;
      pos = pm;
      q = qm;
      acc = q * last_accel + g();
      return;
    }
    const double w = p.pos_bandwidth_rad_s, wb = p.accel_bias_bandwidth_rad_s;
    const double lp = (2 * w + wb) * p.mocap_period_s;
    const double lv = (w * w + 2 * w * wb) * p.mocap_period_s;
    const double la = w * w * wb * p.mocap_period_s;
    const double lq = 1 - std::exp(-p.att_gain_1_s * p.mocap_period_s);
    const double lb = p.gyro_bias_gain_1_s2 * p.mocap_period_s;
    const Vec3 ep = pm - pos;
    const Vec3 dth = log(qm * q.conjugate());
    bias -= lb * (q.conjugate() * dth);
    abias -= la * ep;
    pos += lp * ep;
    vel += lv * ep;
    q = (rot(lq * dth) * q).normalized();
    acc = q * last_accel + g();
  }
};

double state_difference(const EstimatorState& a, const EstimatorState& b) {
  return std::max({(a.p_WB_W - b.p_WB_W).norm(), (a.v_WB_W - b.v_WB_W).norm(), (a.a_WB_W - b.a_WB_W).norm(),
                   quat_log(a.q_WB * b.q_WB.conjugate()).norm(), (a.gyro_bias_B - b.gyro_bias_B).norm(),
                   (a.accel_bias_W - b.accel_bias_W).norm(), (a.omega_B - b.omega_B).norm()});
}

struct Pose {
  int64_t t_c;
  Vec3 p;
  Quat q;
};

// The samples of one run, the same for every filter.
struct Feed {
  std::vector<std::tuple<int64_t, Vec3, Vec3>> imu;  // t, gyro, accel
  std::vector<Pose> poses;
};

Feed make_feed(int64_t mocap_offset_us, bool poses_in_gap = true) {
  std::mt19937_64 rng(20);
  std::normal_distribution<double> n(0.0, 1.0);
  auto noise = [&](double s) { return Vec3(s * n(rng), s * n(rng), s * n(rng)); };
  const Vec3 bias(0.02, -0.01, 0.015);
  Feed f;
  for (int64_t t = 0; t <= 6000000; t += 2000) {
    if (t > 3000000 && t < 3080000) continue;  // the IMU is silent for 80 ms (> est.max_imu_dt)
    const double ts = static_cast<double>(t) * 1e-6;
    f.imu.emplace_back(t, omega_true(ts) + bias + noise(0.005), specific_force_B(ts) + noise(0.05));
  }
  for (int64_t t = mocap_offset_us; t <= 6000000; t += 10000) {
    const double tc = static_cast<double>(t) * 1e-6;
    if (!poses_in_gap && t > 3000000 && t < 3080000) {
      (void)noise(0), (void)noise(0);  // the same noise for every other pose
      continue;
    }
    Pose p{t, p_true(tc) + noise(3e-4), (q_true(tc) * ReferenceFilter::rot(noise(2e-3))).normalized()};
    if (f.poses.empty()) {  // the first pose, far off the truth
      p.p += Vec3(0.05, -0.03, 0.02);
      p.q = (ReferenceFilter::rot(Vec3(0.03, -0.04, 0.02)) * p.q).normalized();
    }
    f.poses.push_back(p);
  }
  return f;
}

// Feeds `est` every IMU sample and the poses captured up to `cutoff_us`, each `latency_us` after
// its capture (0: when the IMU sample of its capture time, or the next one, comes) — but the first,
// which initialises the estimator, at once. Calls each(t) after every sample.
void run_feed(Estimator& est, const Feed& f, int64_t latency_us, int64_t cutoff_us,
              const std::function<void(int64_t)>& each = nullptr) {
  std::size_t k = 0;
  for (const auto& [t, gyro, accel] : f.imu) {
    est.propagate(t, gyro, accel);
    while (k < f.poses.size() && f.poses[k].t_c <= cutoff_us &&
           f.poses[k].t_c + (k == 0 ? 0 : latency_us) <= t) {
      const MocapStatus st = est.fuse_mocap(f.poses[k].t_c, f.poses[k].p, f.poses[k].q);
      EXPECT_NE(st, MocapStatus::kTooOld) << "pose " << f.poses[k].t_c;
      ++k;
    }
    if (each) each(t);
  }
}

}  // namespace

TEST(Estimator, OnTimeFusionFollowsTheFilterOfTheHeader) {
  // The reference fuses a pose at its capture time, which must be a sample time: no poses while
  // the IMU is silent.
  const Feed f = make_feed(0, false);
  Estimator est{EstimatorParams{}};
  ReferenceFilter ref{EstimatorParams{}};
  std::size_t k = 0, ki = 0;
  double worst = 0;
  run_feed(est, f, 0, INT64_MAX, [&](int64_t t) {
    const auto& [ti, gyro, accel] = f.imu[ki++];
    ref.imu(ti, gyro, accel);
    while (k < f.poses.size() && f.poses[k].t_c <= t) {
      ref.pose(f.poses[k].p, f.poses[k].q);
      ++k;
    }
    if (!est.valid()) return;
    const EstimatorState& s = est.state();
    worst = std::max({worst, (s.p_WB_W - ref.pos).norm(), (s.v_WB_W - ref.vel).norm(),
                      (s.a_WB_W - ref.acc).norm(), quat_log(s.q_WB * ref.q.conjugate()).norm(),
                      (s.gyro_bias_B - ref.bias).norm(), (s.accel_bias_W - ref.abias).norm()});
  });
  EXPECT_LT(worst, 1e-9);
  // And the run is a real test of the corrections: the estimate converged from its large error.
  const EstimatorState& s = est.state();
  EXPECT_LT((s.p_WB_W - p_true(6.0)).norm(), 2e-3);
  EXPECT_LT((s.gyro_bias_B - Vec3(0.02, -0.01, 0.015)).norm(), 1e-2);
}

TEST(Estimator, ADelayedPoseIsCarriedToThePresentExactly) {
  for (const int64_t offset : {0, 700}) {  // captures on the IMU grid, and 0.7 ms past it
    const Feed f = make_feed(offset);
    int compared = 0;
    double worst = 0, largest_effect = 0;
    for (int64_t cutoff = 150000 + offset; cutoff < 5900000; cutoff += 290000) {
      Estimator delayed{EstimatorParams{}}, on_time{EstimatorParams{}};
      run_feed(delayed, f, 40000, cutoff);
      run_feed(on_time, f, 0, cutoff);
      worst = std::max(worst, state_difference(delayed.state(), on_time.state()));
      // The poses in flight matter: without them (cutoff 40 ms earlier) the state differs.
      Estimator fewer{EstimatorParams{}};
      run_feed(fewer, f, 0, cutoff - 40000);
      largest_effect = std::max(largest_effect, state_difference(fewer.state(), on_time.state()));
      ++compared;
    }
    EXPECT_GE(compared, 19);
    EXPECT_EQ(worst, 0.0) << "capture offset " << offset << " us";
    EXPECT_GT(largest_effect, 1e-6) << "capture offset " << offset << " us";
  }
}
