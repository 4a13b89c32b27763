#include "hil/control/estimator.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace hil::control {

Quat quat_exp(const Vec3& r) {
  const double angle = r.norm();
  if (angle < 1e-9) {  // second-order series, then normalise
    Quat q(1.0, 0.5 * r.x(), 0.5 * r.y(), 0.5 * r.z());
    q.normalize();
    return q;
  }
  const double s = std::sin(0.5 * angle) / angle;
  return Quat(std::cos(0.5 * angle), s * r.x(), s * r.y(), s * r.z());
}

Vec3 quat_log(const Quat& q_in) {
  Quat q = q_in;
  if (q.w() < 0) q.coeffs() = -q.coeffs();  // shortest way
  const Vec3 v(q.x(), q.y(), q.z());
  const double sn = v.norm();
  if (sn < 1e-12) return 2.0 * v;
  const double angle = 2.0 * std::atan2(sn, q.w());
  return v * (angle / sn);
}

Estimator::Estimator(const EstimatorParams& p) : p_(p) {
  auto pos = [](double x) { return std::isfinite(x) && x > 0; };
  if (!pos(p.gravity_m_s2)) throw std::invalid_argument("est: gravity must be > 0");
  if (!pos(p.att_gain_1_s)) throw std::invalid_argument("est.att_gain must be > 0");
  if (!(std::isfinite(p.gyro_bias_gain_1_s2) && p.gyro_bias_gain_1_s2 >= 0))
    throw std::invalid_argument("est.gyro_bias_gain must be >= 0");
  if (!pos(p.pos_bandwidth_rad_s)) throw std::invalid_argument("est.pos_bandwidth must be > 0");
  if (!(std::isfinite(p.accel_bias_bandwidth_rad_s) && p.accel_bias_bandwidth_rad_s >= 0))
    throw std::invalid_argument("est.accel_bias_bandwidth must be >= 0");
  if (!pos(p.mocap_period_s)) throw std::invalid_argument("est.mocap_period must be > 0");
  if (!pos(p.max_mocap_age_s)) throw std::invalid_argument("est.mocap_max_age must be > 0");
  if (!pos(p.max_imu_dt_s)) throw std::invalid_argument("est.max_imu_dt must be > 0");
  if (!pos(p.imu_period_s)) throw std::invalid_argument("est.imu_period must be > 0");
  if (kHistory * p.imu_period_s < p.max_mocap_age_s)
    throw std::invalid_argument("est.mocap_max_age exceeds the history (128 IMU periods of est.imu_period)");
  const double w = p.pos_bandwidth_rad_s, wb = p.accel_bias_bandwidth_rad_s;
  l_p_ = (2.0 * w + wb) * p.mocap_period_s;
  l_v_ = (w * w + 2.0 * w * wb) * p.mocap_period_s;
  l_a_ = w * w * wb * p.mocap_period_s;
  if (!(l_p_ < 1.0))
    throw std::invalid_argument(
        "est.pos_bandwidth too high for est.mocap_period (needs (2*bw + accel_bias_bw)*period < 1)");
  l_q_ = 1.0 - std::exp(-p.att_gain_1_s * p.mocap_period_s);
  l_b_ = p.gyro_bias_gain_1_s2 * p.mocap_period_s;
}

void Estimator::reset() {
  s_ = EstimatorState{};
  have_imu_ = false;
  hist_size_ = 0;
  hist_head_ = 0;
  last_fused_t_us_ = 0;
  pending_ = false;
}

void Estimator::push(const Entry& e) {
  hist_head_ = (hist_head_ + 1) % kHistory;
  hist_[static_cast<size_t>(hist_head_)] = e;
  hist_size_ = std::min(hist_size_ + 1, kHistory);
}

void Estimator::integrate(const Entry& prev, Entry& cur) const {
  const Vec3 g = p_.gravity_m_s2 * z_hat();
  if (!cur.integrated) {  // restart: hold the state, refresh the acceleration
    cur.p = prev.p;
    cur.v = prev.v;
    cur.q = prev.q;
    cur.a = cur.q * cur.accel + g;
    return;
  }
  const double dt = us_to_s(cur.t_us - prev.t_us);
  const Vec3 omega = 0.5 * (prev.gyro + cur.gyro) - s_.gyro_bias_B;
  cur.q = prev.q * quat_exp(omega * dt);
  cur.q.normalize();
  cur.a = cur.q * cur.accel + g;
  cur.v = prev.v + (0.5 * (prev.a + cur.a) - s_.accel_bias_W) * dt;
  cur.p = prev.p + 0.5 * (prev.v + cur.v) * dt;
}

void Estimator::publish() {
  const Entry& e = hist_[static_cast<size_t>(hist_head_)];
  s_.t_us = e.t_us;
  s_.p_WB_W = e.p;
  s_.v_WB_W = e.v;
  s_.a_WB_W = e.a;
  s_.q_WB = e.q;
  s_.omega_B = last_gyro_B_ - s_.gyro_bias_B;
}

ImuStatus Estimator::propagate(int64_t t_us, const Vec3& gyro, const Vec3& accel) {
  if (!all_finite(gyro) || !all_finite(accel)) return ImuStatus::kNonFinite;
  if (have_imu_ && t_us <= last_imu_t_us_) return ImuStatus::kTimeNotIncreasing;
  const bool first = !have_imu_;
  const int64_t dt_us = t_us - last_imu_t_us_;
  have_imu_ = true;
  last_imu_t_us_ = t_us;
  last_gyro_B_ = gyro;
  last_accel_B_ = accel;
  if (!s_.valid) return ImuStatus::kOk;  // nothing to integrate before the first pose
  const Entry& prev = hist_[static_cast<size_t>(hist_head_)];
  Entry cur;
  cur.gyro = gyro;
  cur.accel = accel;
  // A gap (or a sample not after the newest entry) is not integrated across: restart here.
  cur.integrated = !(first || us_to_s(dt_us) > p_.max_imu_dt_s || t_us <= prev.t_us);
  cur.t_us = std::max(prev.t_us, t_us);
  integrate(prev, cur);
  push(cur);
  publish();
  fuse_pending();
  return cur.integrated || first ? ImuStatus::kOk : ImuStatus::kGapNotIntegrated;
}

void Estimator::fuse_pending() {
  if (pending_ && pending_t_us_ <= s_.t_us) {
    pending_ = false;
    (void)correct(pending_t_us_, pending_p_, pending_q_);
  }
}

MocapStatus Estimator::fuse_mocap(int64_t t_c, const Vec3& p_m, const Quat& q_in) {
  if (!all_finite(p_m) || !all_finite(q_in)) return MocapStatus::kNonFinite;
  const double n = q_in.norm();
  if (!(std::abs(n - 1.0) <= 0.1)) return MocapStatus::kBadQuaternion;
  const Quat q_m = q_in.normalized();
  if (!s_.valid) {
    s_.valid = true;
    s_.gyro_bias_B.setZero();
    s_.accel_bias_W.setZero();
    Entry e;
    e.t_us = have_imu_ ? std::max(last_imu_t_us_, t_c) : t_c;
    e.p = p_m;
    e.q = q_m;
    e.gyro = last_gyro_B_;
    e.accel = last_accel_B_;
    e.a = have_imu_ ? Vec3(q_m * last_accel_B_ + p_.gravity_m_s2 * z_hat()) : Vec3::Zero();
    e.integrated = false;
    hist_size_ = 0;
    push(e);
    publish();
    s_.omega_B = have_imu_ ? last_gyro_B_ : Vec3::Zero();
    last_fused_t_us_ = t_c;
    return MocapStatus::kInitialised;
  }
  if (t_c <= last_fused_t_us_ || (pending_ && t_c <= pending_t_us_)) return MocapStatus::kOutOfOrder;
  if (t_c > s_.t_us) {
    // Captured after the newest IMU sample: fuse it once the prediction has reached t_c.
    pending_ = true;
    pending_t_us_ = t_c;
    pending_p_ = p_m;
    pending_q_ = q_m;
    return MocapStatus::kDeferred;
  }
  return correct(t_c, p_m, q_m);
}

MocapStatus Estimator::correct(int64_t t_c, const Vec3& p_m, const Quat& q_m) {
  if (us_to_s(s_.t_us - t_c) > p_.max_mocap_age_s) return MocapStatus::kTooOld;
  // The first entry at or after t_c (t_c <= the newest entry's time here).
  int j = hist_size_ - 1;
  while (j > 0 && at(j - 1).t_us >= t_c) --j;
  const Entry& ej = at(j);
  Vec3 p_hat;
  Quat q_hat;
  if (ej.t_us == t_c) {
    p_hat = ej.p;
    q_hat = ej.q;
  } else {
    if (j == 0) return MocapStatus::kTooOld;  // older than the history
    const Entry& eb = at(j - 1);              // eb.t_us < t_c < ej.t_us
    const double a = static_cast<double>(t_c - eb.t_us) / static_cast<double>(ej.t_us - eb.t_us);
    p_hat = eb.p + a * (ej.p - eb.p);
    q_hat = eb.q.slerp(a, ej.q);
  }
  last_fused_t_us_ = t_c;

  const Vec3 e_p = p_m - p_hat;
  const Vec3 dtheta_W = quat_log(q_m * q_hat.conjugate());
  const Vec3 dp = l_p_ * e_p;
  const Vec3 dv = l_v_ * e_p;
  const Quat dq = quat_exp(l_q_ * dtheta_W);
  s_.gyro_bias_B -= l_b_ * (q_hat.conjugate() * dtheta_W);
  s_.accel_bias_W -= l_a_ * e_p;

  Entry& e = at(j);
  e.p += dp + dv * us_to_s(e.t_us - t_c);
  e.v += dv;
  e.q = dq * e.q;
  e.q.normalize();
  e.a = e.q * e.accel + p_.gravity_m_s2 * z_hat();
  for (int k = j + 1; k < hist_size_; ++k) integrate(at(k - 1), at(k));
  publish();
  return MocapStatus::kOk;
}

}  // namespace hil::control
