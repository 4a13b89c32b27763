// Test rig: a VehicleController fed by a simple rigid-body quadrotor written here (NOT the plant),
// with IMU at 500 Hz, mocap at 100 Hz (with latency), ESC Status at 20 Hz per ESC and NodeStatus at
// 1 Hz per node. Every feed can be switched off to provoke failsafes. Time is the IMU timestamp.
//
// Model (world NED, body FRD, the preset of controller/params/pelican.yaml):
//   m v̇ = R (0, 0, −Σ f_i) + m g ẑ + f_ext,      ṗ = v
//   J ω̇ = Σ (−y_i f_i, x_i f_i, s_i k_m ω_i²) − ω × J ω,   q̇ = ½ q ⊗ (0, ω)
//   f_i = k_f ω_i², ω_i → ω_max · cmd_i / 8191 with first-order lags 0.0125 s up / 0.025 s down.
// RK4 at 0.5 ms, rotor speeds integrated exactly per substep. While `frozen` the body is held still
// (a test stand) and rotors spin freely. With `floor`, a ground at z = 0 pushes back (spring-damper,
// no friction), and the accelerometer feels it.
// Sensors carry a little noise (a fixed pseudo-random sequence: gyro 1e-5 rad/s, accelerometer
// 1e-4 m/s², mocap 1e-6 m and 1e-6 rad), as real ones do: a reading repeated bit for bit is a stuck
// sensor to the controller (failsafe.hpp). `sensor_noise = false` makes them exact.
#pragma once

#include <array>
#include <cmath>
#include <functional>

#include "hil/control/vehicle_controller.hpp"

namespace hil::control::test {

struct Body {
  Vec3 p = Vec3(0, 0, -1);
  Vec3 v = Vec3::Zero();
  Quat q = Quat::Identity();
  Vec3 w = Vec3::Zero();
};

class Rig {
 public:
  static constexpr double kM = 1.6, kG = 9.80665, kL = 0.21, kKf = 8.54858e-6, kKm = 0.016 * 8.54858e-6,
                          kWmax = 838.0;
  static constexpr int64_t kImuDt = 2000, kMocapDt = 10000, kEscDt = 50000, kNodeDt = 1000000;

  explicit Rig(const ControllerConfig& cfg) : ctl(cfg) {}

  VehicleController ctl;
  Body body;
  bool frozen = true;
  bool floor = false;  // a ground at z = 0: spring-damper 2000 N/m, 150 N·s/m (felt by the IMU)
  bool mocap_on = true;
  int64_t mocap_latency_us = 10000;
  std::array<bool, 4> esc_status_on{true, true, true, true};
  std::array<int32_t, 4> esc_rpm{5000, 5000, 5000, 5000};  // what each ESC's Status reports
  bool sensor_noise = true;
  std::array<bool, 7> node_on{true, true, true, true, true, true, true};  // GS, IMU, mocap, ESC0..3
  std::function<Vec3(int64_t)> f_ext = [](int64_t) { return Vec3::Zero(); };
  std::function<void(ImuSample&)> imu_tamper;    // e.g. inject NaN
  std::function<void(MocapPose&)> mocap_tamper;  // applied at capture
  std::function<bool(int64_t)> imu_drop;         // true: the sample at this time is never sent
  int64_t t_us = 0;
  std::array<double, 4> omega{};
  std::array<int16_t, 4> cmd{};
  ControlOutput last;
  int outputs = 0;

  /// Runs until t_end_us (inclusive), one controller step per IMU sample.
  void run_until(int64_t t_end_us, const std::function<void(const Rig&)>& each = nullptr) {
    while (t_us + kImuDt <= t_end_us) {
      physics(kImuDt);
      t_us += kImuDt;
      feed_slow();
      if (imu_drop && imu_drop(t_us)) continue;
      ImuSample s = imu_sample();
      if (imu_tamper) imu_tamper(s);
      last = ctl.step(s);
      ++outputs;
      cmd = last.esc_cmd;
      if (each) each(*this);
    }
  }

  CommandResult command(bool arm, Mode mode, const Vec3& p_ref, const Vec3& f_v = Vec3::Zero(),
                        uint8_t src = 40, double yaw = 0.0) {
    InteractionCommand c;
    c.source_node_id = src;
    c.arm = arm;
    c.mode = mode;
    c.p_ref_W_m = p_ref;
    c.f_v_W_N = f_v;
    c.yaw_ref_rad = yaw;
    return ctl.on_command(c);
  }

  ImuSample imu_sample() {
    ImuSample s;
    s.t_us = t_us;
    s.gyro_B_rad_s = body.w + noise3(1e-5);
    const Vec3 a = frozen ? Vec3::Zero() : accel(body, thrusts());
    s.accel_B_m_s2 = body.q.conjugate() * (a - kG * Vec3::UnitZ()) + noise3(1e-4);
    return s;
  }

 private:
  // Poses on their way (latency): a fixed ring, so the rig allocates nothing while it runs.
  std::array<MocapPose, 64> in_flight_{};
  size_t head_ = 0, count_ = 0;
  uint64_t lcg_ = 0x9E3779B97F4A7C15ull;

  // Uniform in [-a, a] per axis (a 64-bit LCG: the same sequence on every machine), 0 without noise.
  Vec3 noise3(double a) {
    Vec3 v;
    for (int i = 0; i < 3; ++i) {
      lcg_ = lcg_ * 6364136223846793005ull + 1442695040888963407ull;
      v[i] = sensor_noise ? a * (static_cast<double>(lcg_ >> 11) * 0x1.0p-52 - 1.0) : 0.0;
    }
    return v;
  }

  std::array<double, 4> thrusts() const {
    std::array<double, 4> f{};
    for (size_t i = 0; i < 4; ++i) f[i] = kKf * omega[i] * omega[i];
    return f;
  }
  Vec3 accel(const Body& b, const std::array<double, 4>& f) const {
    const double total = f[0] + f[1] + f[2] + f[3];
    Vec3 ground = Vec3::Zero();
    if (floor && b.p.z() > 0) ground.z() = -std::max(0.0, 2000.0 * b.p.z() + 150.0 * b.v.z());
    return (b.q * Vec3(0, 0, -total) + kM * kG * Vec3::UnitZ() + f_ext(t_us) + ground) / kM;
  }
  Vec3 torque(const Body& b) const {
    const double x[4] = {kL, 0, -kL, 0}, y[4] = {0, kL, 0, -kL}, s[4] = {1, -1, 1, -1};
    const Vec3 J(0.016, 0.016, 0.032);
    Vec3 m = Vec3::Zero();
    for (size_t i = 0; i < 4; ++i) {
      const double f = kKf * omega[i] * omega[i];
      m += Vec3(-y[i] * f, x[i] * f, s[i] * kKm * omega[i] * omega[i]);
    }
    return m - b.w.cross(J.cwiseProduct(b.w));
  }
  struct Deriv {
    Vec3 dp, dv;
    Eigen::Vector4d dq;
    Vec3 dw;
  };
  Deriv deriv(const Body& b) const {
    const Vec3 J(0.016, 0.016, 0.032);
    const Quat wq(0, b.w.x(), b.w.y(), b.w.z());
    const Quat qd = b.q * wq;
    return {b.v, accel(b, thrusts()), 0.5 * Eigen::Vector4d(qd.w(), qd.x(), qd.y(), qd.z()),
            torque(b).cwiseQuotient(J)};
  }
  static Body add(const Body& b, const Deriv& d, double h) {
    Body o = b;
    o.p += h * d.dp;
    o.v += h * d.dv;
    o.q = Quat(b.q.w() + h * d.dq[0], b.q.x() + h * d.dq[1], b.q.y() + h * d.dq[2], b.q.z() + h * d.dq[3]);
    o.w += h * d.dw;
    return o;
  }
  void physics(int64_t dt_us) {
    const int sub = 4;
    const double h = dt_us * 1e-6 / sub;
    for (int k = 0; k < sub; ++k) {
      for (size_t i = 0; i < 4; ++i) {  // first-order motor, exact over the substep
        const double target = cmd[i] <= 0 ? 0.0 : kWmax * cmd[i] / 8191.0;
        const double tau = target > omega[i] ? 0.0125 : 0.025;
        omega[i] = target + (omega[i] - target) * std::exp(-h / tau);
      }
      if (frozen) continue;
      const Deriv k1 = deriv(body);
      const Deriv k2 = deriv(add(body, k1, h / 2));
      const Deriv k3 = deriv(add(body, k2, h / 2));
      const Deriv k4 = deriv(add(body, k3, h));
      body.p += h / 6 * (k1.dp + 2 * k2.dp + 2 * k3.dp + k4.dp);
      body.v += h / 6 * (k1.dv + 2 * k2.dv + 2 * k3.dv + k4.dv);
      const Eigen::Vector4d dq = h / 6 * (k1.dq + 2 * k2.dq + 2 * k3.dq + k4.dq);
      body.q =
          Quat(body.q.w() + dq[0], body.q.x() + dq[1], body.q.y() + dq[2], body.q.z() + dq[3]).normalized();
      body.w += h / 6 * (k1.dw + 2 * k2.dw + 2 * k3.dw + k4.dw);
    }
  }
  void feed_slow() {
    if (t_us % kMocapDt == 0 && mocap_on && count_ < in_flight_.size()) {
      MocapPose& p = in_flight_[(head_ + count_++) % in_flight_.size()];
      const Vec3 dq = noise3(1e-6);
      p = {t_us, body.p + noise3(1e-6),
           (body.q * Quat(1.0, 0.5 * dq.x(), 0.5 * dq.y(), 0.5 * dq.z())).normalized()};
      if (mocap_tamper) mocap_tamper(p);
    }
    while (count_ > 0 && in_flight_[head_].t_capture_us + mocap_latency_us <= t_us) {
      ctl.on_mocap(in_flight_[head_]);
      head_ = (head_ + 1) % in_flight_.size();
      --count_;
    }
    if (t_us % kEscDt == 0)
      for (uint8_t i = 0; i < 4; ++i)
        if (esc_status_on[i]) ctl.on_esc_status(EscStatus{i, 0, 16.0f, 2.0f, 300.0f, esc_rpm[i]});
    if (t_us % kNodeDt == 0) {
      const uint8_t ids[7] = {40, 30, 31, 20, 21, 22, 23};
      for (size_t i = 0; i < 7; ++i)
        if (node_on[i]) ctl.on_node_status(NodeStatusSeen{ids[i], 0, 0, 1});
    }
  }
};

}  // namespace hil::control::test
