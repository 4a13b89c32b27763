// State estimator: attitude and rate from the gyro fused with the mocap attitude; position and
// velocity from mocap (with its latency) fused with the accelerometer's specific force.
//
// Frames: q_WB body FRD → world NED; gyro ω_B [rad/s] and specific force f_B [m/s²] in B (an
// accelerometer at rest and level reads f_B = (0, 0, −g)); mocap p_WB_W [m] and q_WB in W. The IMU is
// at the centre of gravity and the mocap pose is that of the body origin. Mocap timestamps are
// capture times in the IMU's time base (int64 µs).
//
// Prediction, per IMU sample k (trapezoidal, second order):
//   ω̂ = ½(ω_{k−1} + ω_k) − b̂,           q ← q ⊗ exp(ω̂ Δt)
//   a_k = R(q) f_k + g ẑ,                  v ← v + ½(a_{k−1} + a_k) Δt,   p ← p + ½(v_old + v) Δt
// A gap Δt > max_imu_dt_s is not integrated across (the state is held; the failsafe judges the gap).
//
// Correction, per mocap pose captured at t_c ≤ t (a complementary filter with a delayed horizon):
//   the state at t_c is looked up in a history of the last kHistory IMU steps (linear interpolation),
//   e_p = p_m − p̂(t_c),  δθ_W = log(q_m ⊗ q̂(t_c)⁻¹) (world-frame rotation vector, shortest way),
//   Δp = l_p e_p, Δv = l_v e_p with l_p = 2 ω_p T_m, l_v = ω_p² T_m (critically damped observer of
//   bandwidth ω_p per axis; T_m the nominal mocap period; l_p < 1 is checked),
//   attitude: q ← exp(l_q δθ_W) ⊗ q with l_q = 1 − e^{−k_q T_m},
//   gyro bias: b̂ ← b̂ − k_b T_m R̂(t_c)ᵀ δθ_W.
// Because the prediction is linear in (p, v) and the attitude correction is a world-frame rotation
// that commutes with the body-frame propagation, the correction made at t_c is carried exactly to
// the present: p(t) += Δp + Δv (t − t_c), v(t) += Δv, q(t) ← exp(l_q δθ_W) ⊗ q(t), and likewise to every
// history entry after t_c (so the next delayed pose compares against corrected history).
// A pose captured after the newest IMU sample is kept (one slot) and fused as soon as the prediction
// reaches its capture time. Poses older than the history (or than max_mocap_age_s), out of order, non-finite
// or with a quaternion norm off by more than 0.1 are rejected with a named status.
//
// Initialisation: the first accepted pose sets p, q (v = 0, b̂ = 0). Before it, valid() is false.
#pragma once

#include <array>
#include <cstdint>

#include "hil/control/types.hpp"

namespace hil::control {

struct EstimatorParams {
  double gravity_m_s2 = kStandardGravity;
  double att_gain_1_s = 2.0;         ///< k_q > 0
  double gyro_bias_gain_1_s2 = 0.5;  ///< k_b ≥ 0
  double pos_bandwidth_rad_s = 8.0;  ///< ω_p > 0
  double mocap_period_s = 0.01;      ///< T_m > 0, nominal
  double max_mocap_age_s = 0.2;      ///< poses older than this at fusion are rejected
  double max_imu_dt_s = 0.05;        ///< longer IMU gaps are not integrated
  double imu_period_s = 0.002;       ///< nominal; kHistory · imu_period_s must cover max_mocap_age_s
};

struct EstimatorState {
  bool valid = false;
  int64_t t_us = 0;            ///< time of the newest IMU sample integrated
  Vec3 p_WB_W = Vec3::Zero();  ///< [m]
  Vec3 v_WB_W = Vec3::Zero();  ///< [m/s]
  Vec3 a_WB_W = Vec3::Zero();  ///< [m/s²], R f_B + g ẑ at the newest sample
  Quat q_WB = Quat::Identity();
  Vec3 omega_B = Vec3::Zero();      ///< bias-corrected body rate [rad/s]
  Vec3 gyro_bias_B = Vec3::Zero();  ///< [rad/s]
};

enum class ImuStatus : uint8_t { kOk = 0, kNonFinite, kTimeNotIncreasing, kGapNotIntegrated };
/// kDeferred: captured after the newest IMU sample; fused as soon as the prediction reaches t_c
/// (one slot; a newer deferred pose replaces it).
enum class MocapStatus : uint8_t {
  kOk = 0,
  kInitialised,
  kDeferred,
  kNonFinite,
  kBadQuaternion,
  kTooOld,
  kOutOfOrder
};

class Estimator {
 public:
  static constexpr int kHistory = 128;

  /// Throws std::invalid_argument naming the field.
  explicit Estimator(const EstimatorParams& params);

  ImuStatus propagate(int64_t t_us, const Vec3& gyro_B, const Vec3& accel_B);
  MocapStatus fuse_mocap(int64_t t_capture_us, const Vec3& p_WB_W, const Quat& q_WB);

  const EstimatorState& state() const { return s_; }
  bool valid() const { return s_.valid; }
  void reset();

 private:
  struct Entry {
    int64_t t_us;
    Vec3 p, v;
    Quat q;
  };
  void push_history();
  bool lookup(int64_t t_us, Vec3& p, Quat& q) const;
  void fuse_pending();
  MocapStatus correct(int64_t t_c, const Vec3& p_m, const Quat& q_m);

  EstimatorParams p_;
  double l_p_, l_v_, l_q_, l_b_;
  EstimatorState s_;
  bool have_imu_ = false;
  int64_t last_imu_t_us_ = 0;
  Vec3 last_gyro_B_ = Vec3::Zero();
  int64_t last_fused_t_us_ = 0;
  bool pending_ = false;
  int64_t pending_t_us_ = 0;
  Vec3 pending_p_ = Vec3::Zero();
  Quat pending_q_ = Quat::Identity();
  std::array<Entry, kHistory> hist_{};
  int hist_head_ = 0;  // index of the newest entry
  int hist_size_ = 0;
};

/// exp of a rotation vector (rad) as a unit quaternion, and its inverse (shortest rotation).
Quat quat_exp(const Vec3& rotation_vector);
Vec3 quat_log(const Quat& q);

}  // namespace hil::control
