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
  if (!pos(p.mocap_period_s)) throw std::invalid_argument("est.mocap_period must be > 0");
  if (!pos(p.max_mocap_age_s)) throw std::invalid_argument("est.mocap_max_age must be > 0");
  if (!pos(p.max_imu_dt_s)) throw std::invalid_argument("est.max_imu_dt must be > 0");
  if (!pos(p.imu_period_s)) throw std::invalid_argument("est.imu_period must be > 0");
  if (kHistory * p.imu_period_s < p.max_mocap_age_s)
    throw std::invalid_argument("est.mocap_max_age exceeds the history (128 IMU periods of est.imu_period)");
  l_p_ = 2.0 * p.pos_bandwidth_rad_s * p.mocap_period_s;
  l_v_ = p.pos_bandwidth_rad_s * p.pos_bandwidth_rad_s * p.mocap_period_s;
  if (!(l_p_ < 1.0))
    throw std::invalid_argument("est.pos_bandwidth too high for est.mocap_period (needs 2*bw*period < 1)");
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

void Estimator::push_history() {
  hist_head_ = (hist_head_ + 1) % kHistory;
  hist_[static_cast<size_t>(hist_head_)] = Entry{s_.t_us, s_.p_WB_W, s_.v_WB_W, s_.q_WB};
  hist_size_ = std::min(hist_size_ + 1, kHistory);
}

ImuStatus Estimator::propagate(int64_t t_us, const Vec3& gyro, const Vec3& accel) {
  if (!all_finite(gyro) || !all_finite(accel)) return ImuStatus::kNonFinite;
  if (have_imu_ && t_us <= last_imu_t_us_) return ImuStatus::kTimeNotIncreasing;
  const bool first = !have_imu_;
  const int64_t dt_us = t_us - last_imu_t_us_;
  const Vec3 gyro_prev = last_gyro_B_;
  have_imu_ = true;
  last_imu_t_us_ = t_us;
  last_gyro_B_ = gyro;
  if (!s_.valid) return ImuStatus::kOk;  // nothing to integrate before the first pose
  const double g = p_.gravity_m_s2;
  if (first || us_to_s(dt_us) > p_.max_imu_dt_s || t_us <= s_.t_us) {
    // Restart the integration here: hold the state, refresh the rate and acceleration.
    s_.t_us = std::max(s_.t_us, t_us);
    s_.omega_B = gyro - s_.gyro_bias_B;
    s_.a_WB_W = s_.q_WB * accel + g * z_hat();
    push_history();
    fuse_pending();
    return first ? ImuStatus::kOk : ImuStatus::kGapNotIntegrated;
  }
  const double dt = us_to_s(t_us - s_.t_us);
  const Vec3 omega = 0.5 * (gyro_prev + gyro) - s_.gyro_bias_B;
  s_.q_WB = s_.q_WB * quat_exp(omega * dt);
  s_.q_WB.normalize();
  const Vec3 a = s_.q_WB * accel + g * z_hat();
  const Vec3 v_old = s_.v_WB_W;
  s_.v_WB_W += 0.5 * (s_.a_WB_W + a) * dt;
  s_.p_WB_W += 0.5 * (v_old + s_.v_WB_W) * dt;
  s_.a_WB_W = a;
  s_.omega_B = gyro - s_.gyro_bias_B;
  s_.t_us = t_us;
  push_history();
  fuse_pending();
  return ImuStatus::kOk;
}

void Estimator::fuse_pending() {
  if (pending_ && pending_t_us_ <= s_.t_us) {
    pending_ = false;
    (void)correct(pending_t_us_, pending_p_, pending_q_);
  }
}

bool Estimator::lookup(int64_t t, Vec3& p, Quat& q) const {
  // Walk from the newest entry back to the first one at or before t, interpolate towards the next.
  if (hist_size_ == 0) return false;
  int idx = hist_head_;
  const Entry* newer = nullptr;
  for (int n = 0; n < hist_size_; ++n) {
    const Entry& e = hist_[static_cast<size_t>(idx)];
    if (e.t_us <= t) {
      if (newer == nullptr || newer->t_us == e.t_us) {
        p = e.p;
        q = e.q;
      } else {
        const double a = static_cast<double>(t - e.t_us) / static_cast<double>(newer->t_us - e.t_us);
        p = e.p + a * (newer->p - e.p);
        q = e.q.slerp(a, newer->q);
      }
      return true;
    }
    newer = &e;
    idx = (idx + kHistory - 1) % kHistory;
  }
  return false;  // older than the history
}

MocapStatus Estimator::fuse_mocap(int64_t t_c, const Vec3& p_m, const Quat& q_in) {
  if (!all_finite(p_m) || !all_finite(q_in)) return MocapStatus::kNonFinite;
  const double n = q_in.norm();
  if (!(std::abs(n - 1.0) <= 0.1)) return MocapStatus::kBadQuaternion;
  const Quat q_m = q_in.normalized();
  if (!s_.valid) {
    s_.valid = true;
    s_.t_us = have_imu_ ? std::max(last_imu_t_us_, t_c) : t_c;
    s_.p_WB_W = p_m;
    s_.v_WB_W.setZero();
    s_.a_WB_W.setZero();
    s_.q_WB = q_m;
    s_.gyro_bias_B.setZero();
    s_.omega_B = have_imu_ ? last_gyro_B_ : Vec3::Zero();
    hist_size_ = 0;
    push_history();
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
  const int64_t t_eff = t_c;
  if (us_to_s(s_.t_us - t_eff) > p_.max_mocap_age_s) return MocapStatus::kTooOld;
  Vec3 p_hat;
  Quat q_hat;
  if (!lookup(t_eff, p_hat, q_hat)) return MocapStatus::kTooOld;
  last_fused_t_us_ = t_c;

  const Vec3 e_p = p_m - p_hat;
  const Vec3 dtheta_W = quat_log(q_m * q_hat.conjugate());
  const Vec3 dp = l_p_ * e_p;
  const Vec3 dv = l_v_ * e_p;
  const Quat dq = quat_exp(l_q_ * dtheta_W);
  s_.gyro_bias_B -= l_b_ * (q_hat.conjugate() * dtheta_W);

  auto correct = [&](int64_t t, Vec3& p, Vec3& v, Quat& q) {
    p += dp + dv * us_to_s(t - t_eff);
    v += dv;
    q = dq * q;
    q.normalize();
  };
  correct(s_.t_us, s_.p_WB_W, s_.v_WB_W, s_.q_WB);
  int idx = hist_head_;
  for (int k = 0; k < hist_size_; ++k) {
    Entry& e = hist_[static_cast<size_t>(idx)];
    if (e.t_us < t_eff) break;
    correct(e.t_us, e.p, e.v, e.q);
    idx = (idx + kHistory - 1) % kHistory;
  }
  s_.omega_B = last_gyro_B_ - s_.gyro_bias_B;
  return MocapStatus::kOk;
}

}  // namespace hil::control
