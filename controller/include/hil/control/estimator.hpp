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
//   a_k = R(q) f_k + g ẑ,                  v ← v + (½(a_{k−1} + a_k) − β̂) Δt,   p ← p + ½(v_old + v) Δt
// β̂ [m/s², W] is the acceleration bias: whatever makes the rotated specific force disagree with the
// mocap positions at low frequency — an accelerometer bias, and g times a small error of the
// attitude estimate (the mocap attitude's noise, averaged by the filter, leaves ~1e-4 rad for
// seconds). Without β̂ such a bias β leaves the velocity estimate off by −(2/ω_p) β (a second-order
// observer is type 1 for acceleration), which the impedance's damping K_d^r turns into a force: a
// phantom push that drifts an unanchored axis and biases a steady contact force. The state's a_WB_W
// is R(q) f + g ẑ without β̂ (the force observer's input; force_observer.hpp).
// A gap Δt > max_imu_dt_s is not integrated across (the state is held; the failsafe judges the gap).
//
// Correction, per mocap pose captured at t_c ≤ t (a complementary filter with a delayed horizon):
//   the state at t_c is looked up in a history of the last kHistory IMU steps (linear interpolation
//   between the two samples around t_c), e_p = p_m − p̂(t_c), δθ_W = log(q_m ⊗ q̂(t_c)⁻¹) (world-frame
//   rotation vector, shortest way),
//   Δp = l_p e_p, Δv = l_v e_p, β̂ ← β̂ − l_β e_p, with l_p = (2 ω_p + ω_β) T_m,
//   l_v = (ω_p² + 2 ω_p ω_β) T_m, l_β = ω_p² ω_β T_m: the observer's error poles are (s + ω_p)² (s + ω_β)
//   per axis (critically damped at ω_p, the bias followed at ω_β ≪ ω_p; ω_β = 0 is the plain
//   second-order observer; T_m the nominal mocap period; l_p < 1 is checked),
//   attitude: δq = exp(l_q δθ_W) with l_q = 1 − e^{−k_q T_m},
//   gyro bias: b̂ ← b̂ − k_b T_m R̂(t_c)ᵀ δθ_W.
// Carrying it to the present. The correction is applied to the history entry of the first IMU
// sample at or after t_c, t_j: p_j += Δp + Δv (t_j − t_c), v_j += Δv, q_j ← δq ⊗ q_j, and its
// acceleration is rotated again, a_j = R(q_j) f_j + g ẑ. Then every later entry, up to the present,
// is integrated again from its stored gyro and accelerometer samples with the new biases — the same
// step as the prediction above. So the accelerations integrated since t_j are re-rotated and the
// bias changes are carried forward: the estimate equals, to the last bit, the one a filter would hold
// had the pose been fused at t_j when the sample of t_j came (tested against such a filter written
// in the test). What is left: when t_c falls between two IMU samples, the correction moves to the
// next sample t_j linearly (Δv over t_j − t_c, less than one IMU period, with the accelerations of
// that partial step not re-rotated); in lockstep every capture time is an IMU sample time
// (t_j = t_c) and nothing is left. A re-integration costs one prediction step per IMU sample
// between t_c and the present (5 at a 10 ms mocap latency and 500 Hz).
// A pose captured after the newest IMU sample is kept (one slot) and fused as soon as the prediction
// reaches its capture time. Poses older than the history (or than max_mocap_age_s), out of order, non-finite
// or with a quaternion norm off by more than 0.1 are rejected with a named status.
//
// Initialisation: the first accepted pose sets p, q (v = 0, b̂ = 0). Before it, valid() is false.
// Gaps: an IMU sample more than max_imu_dt_s after the previous one restarts the integration (the
// state is held over the gap), in the prediction and in a re-integration alike.
#pragma once

#include <array>
#include <cstdint>

#include "hil/control/param_table.hpp"
#include "hil/control/types.hpp"

namespace hil::control {

struct EstimatorParams {
  // Defaults: the parameter table's (param_table.hpp).
  double gravity_m_s2 = param_default(ParamId::vehicle_gravity);
  double att_gain_1_s = param_default(ParamId::est_att_gain);          ///< k_q > 0
  double gyro_bias_gain_1_s2 = param_default(ParamId::est_bias_gain);  ///< k_b ≥ 0
  double pos_bandwidth_rad_s = param_default(ParamId::est_pos_bw);     ///< ω_p > 0
  double accel_bias_bandwidth_rad_s =
      param_default(ParamId::est_accel_bias_bw);  ///< ω_β ≥ 0 (0: no acceleration bias state)
  double mocap_period_s = param_default(ParamId::est_mocap_period);  ///< T_m > 0, nominal
  double max_mocap_age_s =
      param_default(ParamId::est_mocap_max_age);  ///< poses older than this at fusion are rejected
  double max_imu_dt_s = param_default(ParamId::est_max_imu_dt);  ///< longer IMU gaps are not integrated
  double imu_period_s = param_default(
      ParamId::est_imu_period);  ///< nominal; kHistory · imu_period_s must cover max_mocap_age_s
};

struct EstimatorState {
  bool valid = false;
  int64_t t_us = 0;            ///< time of the newest IMU sample integrated
  Vec3 p_WB_W = Vec3::Zero();  ///< [m]
  Vec3 v_WB_W = Vec3::Zero();  ///< [m/s]
  Vec3 a_WB_W = Vec3::Zero();  ///< [m/s²], R f_B + g ẑ at the newest sample
  Quat q_WB = Quat::Identity();
  Vec3 omega_B = Vec3::Zero();       ///< bias-corrected body rate [rad/s]
  Vec3 gyro_bias_B = Vec3::Zero();   ///< [rad/s]
  Vec3 accel_bias_W = Vec3::Zero();  ///< β̂ [m/s²]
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
  /// One IMU step: the state after it and the samples it was integrated from.
  struct Entry {
    int64_t t_us = 0;
    Vec3 p = Vec3::Zero(), v = Vec3::Zero(), a = Vec3::Zero();
    Quat q = Quat::Identity();
    Vec3 gyro = Vec3::Zero(), accel = Vec3::Zero();  ///< the raw samples at t_us
    bool integrated = false;  ///< false: the integration restarted here (first entry, or a gap)
  };
  Entry& at(int k) { return hist_[static_cast<size_t>((hist_oldest() + k) % kHistory)]; }
  const Entry& at(int k) const { return hist_[static_cast<size_t>((hist_oldest() + k) % kHistory)]; }
  int hist_oldest() const { return (hist_head_ + kHistory - (hist_size_ - 1)) % kHistory; }
  void push(const Entry& e);
  /// Advances `cur` from `prev` (the prediction step above; holds the state where cur restarts).
  void integrate(const Entry& prev, Entry& cur) const;
  void publish();  ///< s_ from the newest entry
  void fuse_pending();
  MocapStatus correct(int64_t t_c, const Vec3& p_m, const Quat& q_m);

  EstimatorParams p_;
  double l_p_, l_v_, l_a_, l_q_, l_b_;
  EstimatorState s_;
  bool have_imu_ = false;
  int64_t last_imu_t_us_ = 0;
  Vec3 last_gyro_B_ = Vec3::Zero();
  Vec3 last_accel_B_ = Vec3::Zero();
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
