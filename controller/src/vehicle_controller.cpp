#include "hil/control/vehicle_controller.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace hil::control {

std::string_view mode_name(Mode m) {
  switch (m) {
    case Mode::kIdle: return "idle";
    case Mode::kHold: return "hold";
    case Mode::kInteraction: return "interaction";
    case Mode::kLand: return "land";
  }
  return "unknown";
}

std::string_view counter_name(Counter c) {
  switch (c) {
    case Counter::kImuNonFinite: return "imu_non_finite";
    case Counter::kImuTimeNotIncreasing: return "imu_time_not_increasing";
    case Counter::kImuGap: return "imu_gap";
    case Counter::kMocapNonFinite: return "mocap_non_finite";
    case Counter::kMocapBadQuaternion: return "mocap_bad_quaternion";
    case Counter::kMocapTooOld: return "mocap_too_old";
    case Counter::kMocapOutOfOrder: return "mocap_out_of_order";
    case Counter::kMocapStuck: return "mocap_stuck";
    case Counter::kEscStatusBadIndex: return "esc_status_bad_index";
    case Counter::kEscStatusNonFinite: return "esc_status_non_finite";
    case Counter::kCmdForeignSource: return "cmd_foreign_source";
    case Counter::kCmdNonFinite: return "cmd_non_finite";
    case Counter::kCmdBadMode: return "cmd_bad_mode";
    case Counter::kCmdArmUnhealthy: return "cmd_arm_unhealthy";
    case Counter::kCmdFailsafeActive: return "cmd_failsafe_active";
    case Counter::kCmdBadForceLimit: return "cmd_bad_force_limit";
    case Counter::kFvClamped: return "f_v_clamped";
    case Counter::kThrustSingular: return "thrust_singular";
    case Counter::kThrustLimited: return "thrust_limited";
    case Counter::kMixerSaturated: return "mixer_saturated";
    case Counter::kOutputNonFinite: return "output_non_finite";
    case Counter::kCount: break;
  }
  return "unknown";
}

namespace {

double wrap_pi(double a) {
  a = std::remainder(a, 2.0 * std::numbers::pi);
  return a;
}

Vec3 clamp_norm(const Vec3& v, double max_norm) {
  const double n = v.norm();
  return n > max_norm ? Vec3(v * (max_norm / n)) : v;
}

}  // namespace

VehicleController::VehicleController(const ControllerConfig& c)
    : cfg_(c),
      est_(c.est),
      vm_(c.vm, c.coupling),
      imp_(c.imp, ImpedanceDamping::kAbsolute),
      thrust_(c.thrust),
      att_(c.att),
      mixer_(c.rotor),
      fo_(c.fo),
      fl_(c.fl),
      latch_(c.fs.clear_us) {
  thrust_prev_N_ = 0.0;  // zero thrust
  fill_state();
}

bool VehicleController::retune(const ControllerConfig& c) {
  if (!fl_.retune(c.fl)) return false;
  const Vec3 p = vm_.p_W();
  const Vec3 v = vm_.v_W();
  vm_ = VirtualMass(c.vm, c.coupling);
  vm_.reset(p, v);
  imp_ = PositionImpedance(c.imp, ImpedanceDamping::kAbsolute);
  cfg_ = c;
  return true;
}

double VehicleController::current_yaw() const {
  const Mat3 R = est_.state().q_WB.toRotationMatrix();
  return std::atan2(R(1, 0), R(0, 0));
}

bool VehicleController::healthy() const {
  if (!est_.valid() || latch_.active_mask() != 0) return false;
  for (auto t : esc_seen_us_)
    if (!fresh(t, cfg_.fs.esc_timeout_us)) return false;
  if (cfg_.nodes.require_node_status)
    for (size_t i = 0; i < node_seen_us_.size(); ++i) {
      // The shared rule of node_check.hpp (the same one `hil preflight` applies).
      const bool seen = node_seen_us_[i] != kNever;
      const NodeStatusObservation o{seen, seen ? now_us_ - node_seen_us_[i] : 0, node_health_[i],
                                    node_mode_[i]};
      if (check_required_node(o, cfg_.fs.node_status_timeout_us) != NodeProblem::kNone) return false;
    }
  return true;
}

void VehicleController::on_mocap(const MocapPose& pose) {
  // A frozen mocap: every pose equal, bit for bit, to the previous one for fs.mocap_stuck_time.
  if (all_finite(pose.p_WB_W_m) && all_finite(pose.q_WB)) {
    const bool same =
        have_prev_pose_ && pose.p_WB_W_m == prev_pose_p_ && pose.q_WB.coeffs() == prev_pose_q_.coeffs();
    if (!same) {
      mocap_same_since_us_ = kNever;
    } else if (mocap_same_since_us_ == kNever) {
      mocap_same_since_us_ = prev_pose_t_us_;
    }
    have_prev_pose_ = true;
    prev_pose_p_ = pose.p_WB_W_m;
    prev_pose_q_ = pose.q_WB;
    prev_pose_t_us_ = pose.t_capture_us;
    mocap_stuck_ = cfg_.fs.mocap_stuck_us > 0 && mocap_same_since_us_ != kNever &&
                   pose.t_capture_us - mocap_same_since_us_ >= cfg_.fs.mocap_stuck_us;
    if (mocap_stuck_) {  // no information in it: neither fused nor counted as fresh
      bump(Counter::kMocapStuck);
      return;
    }
  }
  const MocapStatus st = est_.fuse_mocap(pose.t_capture_us, pose.p_WB_W_m, pose.q_WB);
  switch (st) {
    case MocapStatus::kOk:
    case MocapStatus::kInitialised:
    case MocapStatus::kDeferred:
      last_mocap_capture_us_ = std::max(last_mocap_capture_us_, pose.t_capture_us);
      break;
    case MocapStatus::kNonFinite:
      bump(Counter::kMocapNonFinite);
      non_finite_event_ = true;
      break;
    case MocapStatus::kBadQuaternion: bump(Counter::kMocapBadQuaternion); break;
    case MocapStatus::kTooOld: bump(Counter::kMocapTooOld); break;
    case MocapStatus::kOutOfOrder: bump(Counter::kMocapOutOfOrder); break;
  }
}

void VehicleController::on_esc_status(const EscStatus& s) {
  if (s.esc_index >= 4) {
    bump(Counter::kEscStatusBadIndex);
    return;
  }
  if (!(std::isfinite(s.voltage_V) && std::isfinite(s.current_A) && std::isfinite(s.temperature_K))) {
    bump(Counter::kEscStatusNonFinite);
    non_finite_event_ = true;
    return;
  }
  stamp(esc_seen_us_[s.esc_index]);
  // A lost rotor: the reported speed far below the commanded one (a dead motor, or an ESC that
  // reports zero rpm under command).
  const size_t i = s.esc_index;
  const double commanded = mixer_.speed_of_command(last_cmd_[i]);
  const double reported = static_cast<double>(s.rpm) * (2.0 * std::numbers::pi / 60.0);
  if (armed() && cfg_.fs.rotor_lost_us > 0 && last_cmd_[i] > 0 &&
      reported < cfg_.fs.rotor_lost_ratio * commanded) {
    if (rotor_low_since_us_[i] == kNever) stamp(rotor_low_since_us_[i]);
  } else {
    rotor_low_since_us_[i] = kNever;
  }
}

void VehicleController::on_node_status(const NodeStatusSeen& s) {
  const auto& n = cfg_.nodes;
  int slot = -1;
  if (s.node_id == n.ground_station)
    slot = 0;
  else if (s.node_id == n.imu)
    slot = 1;
  else if (s.node_id == n.mocap)
    slot = 2;
  else if (s.node_id >= n.esc_base && s.node_id < n.esc_base + 4)
    slot = 3 + (s.node_id - n.esc_base);
  if (slot < 0) return;  // not a node we depend on
  stamp(node_seen_us_[static_cast<size_t>(slot)]);
  node_health_[static_cast<size_t>(slot)] = s.health;
  node_mode_[static_cast<size_t>(slot)] = s.mode;
}

CommandResult VehicleController::on_command(const InteractionCommand& cmd) {
  if (cmd.source_node_id != cfg_.nodes.ground_station) {
    bump(Counter::kCmdForeignSource);
    return CommandResult::kForeignSource;
  }
  if (!all_finite(cmd.f_v_W_N) || !all_finite(cmd.p_ref_W_m) || !std::isfinite(cmd.yaw_ref_rad) ||
      !std::isfinite(cmd.contact_force_limit_N)) {
    bump(Counter::kCmdNonFinite);
    non_finite_event_ = true;
    return CommandResult::kNonFinite;
  }
  const auto mode_value = static_cast<uint8_t>(cmd.mode);
  if (mode_value > static_cast<uint8_t>(Mode::kLand) || (cmd.arm && cmd.mode == Mode::kIdle)) {
    bump(Counter::kCmdBadMode);
    return CommandResult::kBadMode;
  }
  if (!cmd.arm) {  // the kill switch: always obeyed from the ground station
    disarm();
    forced_ = FailsafeAction::kNone;
    fill_state();
    return CommandResult::kAccepted;
  }
  if (!fl_.accepts_operator_bound(cmd.contact_force_limit_N)) {
    bump(Counter::kCmdBadForceLimit);
    return CommandResult::kBadForceLimit;
  }
  const bool reasons_active = latch_.active_mask() != 0;
  if (!armed()) {
    if (!healthy()) {
      bump(Counter::kCmdArmUnhealthy);
      return CommandResult::kArmUnhealthy;
    }
    forced_ = FailsafeAction::kNone;
    yaw_sp_ = current_yaw();
    enter_mode(Mode::kHold, true);  // at the current position; the command's references follow
  } else if (forced_ != FailsafeAction::kNone) {
    const bool more_severe = cmd.mode == Mode::kLand && mode_ != Mode::kLand;
    if (reasons_active && !more_severe) {
      bump(Counter::kCmdFailsafeActive);
      return CommandResult::kFailsafeActive;
    }
    if (!reasons_active) forced_ = FailsafeAction::kNone;
  }
  // References.
  Vec3 f_v = cmd.f_v_W_N;
  const Vec3 lim = Vec3::Constant(cfg_.f_v_max_N);
  if ((f_v.cwiseAbs().array() > lim.array()).any()) bump(Counter::kFvClamped);
  f_v_cmd_W_ = f_v.cwiseMax(-lim).cwiseMin(lim);
  target_p_W_ = cmd.p_ref_W_m;
  yaw_target_ = wrap_pi(cmd.yaw_ref_rad);
  (void)fl_.set_operator_bound(cmd.contact_force_limit_N);  // accepted above
  if (cmd.mode != mode_) enter_mode(cmd.mode, false);
  fill_state();
  return CommandResult::kAccepted;
}

void VehicleController::disarm() {
  mode_ = Mode::kIdle;
  last_cmd_ = {0, 0, 0, 0};
  rotor_low_since_us_ = {kNever, kNever, kNever, kNever};
  landed_since_us_ = kNever;
  fl_.reset();
  att_.reset_integral();
  thrust_prev_N_ = 0.0;
}

void VehicleController::enter_mode(Mode m, bool from_failsafe) {
  const EstimatorState& e = est_.state();
  switch (m) {
    case Mode::kIdle: disarm(); return;
    case Mode::kHold:
      sp_p_W_ = e.p_WB_W;
      if (from_failsafe) target_p_W_ = e.p_WB_W;  // stop where we are
      break;
    case Mode::kInteraction:
      vm_.reset(e.p_WB_W, e.v_WB_W);  // bumpless: the virtual mass starts at the vehicle's state
      fl_.reset();
      break;
    case Mode::kLand:
      sp_p_W_ = e.p_WB_W;
      land_start_us_ = now_us_;
      landed_since_us_ = kNever;
      break;
  }
  mode_ = m;
}

void VehicleController::evaluate_failsafes(int64_t gap_us) {
  const auto& fs = cfg_.fs;
  const int64_t t = now_us_;
  latch_.update(FailsafeReason::kImuSilence, gap_us > fs.imu_timeout_us, t);
  latch_.update(FailsafeReason::kMocapSilence, !fresh(last_mocap_capture_us_, fs.mocap_timeout_us), t);
  bool esc_off = false;
  for (auto s : esc_seen_us_) esc_off = esc_off || !fresh(s, fs.esc_timeout_us);
  latch_.update(FailsafeReason::kEscOffline, esc_off, t);
  latch_.update(FailsafeReason::kNonFinite, non_finite_event_, t);
  non_finite_event_ = false;
  bool node_missing = false;
  if (cfg_.nodes.require_node_status)
    for (auto s : node_seen_us_) node_missing = node_missing || !fresh(s, fs.node_status_timeout_us);
  latch_.update(FailsafeReason::kNodeStatusMissing, node_missing, t);
  latch_.update(
      FailsafeReason::kImuStuck,
      fs.imu_stuck_us > 0 && imu_same_since_us_ != kNever && t - imu_same_since_us_ >= fs.imu_stuck_us, t);
  latch_.update(FailsafeReason::kMocapStuck, mocap_stuck_, t);
  bool rotor_lost = false;
  for (auto since : rotor_low_since_us_)
    rotor_lost = rotor_lost || (since != kNever && since != kPending && t - since >= fs.rotor_lost_us);
  latch_.update(FailsafeReason::kRotorLost, rotor_lost, t);
}

void VehicleController::apply_failsafe_action() {
  const FailsafeAction a = latch_.demanded();
  if (!armed() || a <= forced_) return;
  forced_ = a;
  switch (a) {
    case FailsafeAction::kDisarm: disarm(); break;
    case FailsafeAction::kLand:
      if (mode_ != Mode::kLand) enter_mode(Mode::kLand, true);
      break;
    case FailsafeAction::kHold:
      if (mode_ != Mode::kLand) enter_mode(Mode::kHold, true);
      break;
    case FailsafeAction::kNone: break;
  }
}

const ControlOutput* VehicleController::check_imu_silence(int64_t now_us) {
  if (!have_imu_ || now_us - last_imu_us_ <= cfg_.fs.imu_timeout_us) return nullptr;
  latch_.update(FailsafeReason::kImuSilence, true, now_us);
  apply_failsafe_action();
  out_.esc_cmd = {0, 0, 0, 0};
  if (armed()) disarm();  // cannot happen after the action above; kept as the contract's guarantee
  fill_state();
  return &out_;
}

void VehicleController::fill_state() {
  InteractionStateOut& s = out_.state;
  s.t_us = now_us_;
  s.mode = mode_;
  s.armed = armed();
  s.failsafe_reason = latch_.worst();
  s.failsafe_action = latch_.demanded();
  s.active_reasons = latch_.active_mask();
  s.p_v_W = vm_.p_W();
  s.v_v_W = vm_.v_W();
  s.f_ext_hat_W = fo_.f_ext_hat_W();
  s.f_v_applied_W = f_v_applied_W_;
  s.force_limit_active = fl_.active();
  switch (s.failsafe_action) {
    case FailsafeAction::kNone: out_.health = est_.valid() ? Health::kOk : Health::kWarning; break;
    case FailsafeAction::kHold: out_.health = Health::kWarning; break;
    case FailsafeAction::kLand: out_.health = Health::kError; break;
    case FailsafeAction::kDisarm: out_.health = Health::kCritical; break;
  }
  out_.esc_cmd = armed() ? last_cmd_ : std::array<int16_t, 4>{0, 0, 0, 0};
}

const ControlOutput& VehicleController::step(const ImuSample& imu) {
  out_.thrust_flags = 0;
  out_.mixer_flags = 0;
  if (!all_finite(imu.gyro_B_rad_s) || !all_finite(imu.accel_B_m_s2)) {
    bump(Counter::kImuNonFinite);
    non_finite_event_ = true;  // judged at the next valid sample
    fill_state();
    return out_;
  }
  if (have_imu_ && imu.t_us <= last_imu_us_) {
    bump(Counter::kImuTimeNotIncreasing);
    fill_state();
    return out_;
  }
  const bool first = !have_imu_;
  const int64_t gap_us = first ? 0 : imu.t_us - last_imu_us_;
  // A frozen IMU: every channel equal, bit for bit, to the previous sample's.
  if (!(have_prev_imu_ && imu.gyro_B_rad_s == prev_gyro_ && imu.accel_B_m_s2 == prev_accel_))
    imu_same_since_us_ = kNever;
  else if (imu_same_since_us_ == kNever)
    imu_same_since_us_ = last_imu_us_;
  have_prev_imu_ = true;
  prev_gyro_ = imu.gyro_B_rad_s;
  prev_accel_ = imu.accel_B_m_s2;
  have_imu_ = true;
  now_us_ = imu.t_us;
  last_imu_us_ = imu.t_us;
  if (first) {
    for (auto& s : esc_seen_us_)
      if (s == kPending) s = now_us_;
    for (auto& s : node_seen_us_)
      if (s == kPending) s = now_us_;
  }
  if (gap_us > cfg_.fs.imu_timeout_us) bump(Counter::kImuGap);

  est_.propagate(imu.t_us, imu.gyro_B_rad_s, imu.accel_B_m_s2);
  const double dt_s = first ? cfg_.est.imu_period_s : std::min(us_to_s(gap_us), cfg_.est.max_imu_dt_s);

  // Force observer (eq. 19): the acceleration measured now answers the thrust commanded last step,
  // along the body axis as the attitude holds it now (force_observer.hpp).
  if (est_.valid()) {
    const EstimatorState& e = est_.state();
    const Vec3 u_realised = e.q_WB * Vec3(0, 0, -thrust_prev_N_) + cfg_.mass_kg * cfg_.gravity_m_s2 * z_hat();
    fo_.update(e.a_WB_W, u_realised, dt_s);
  }

  evaluate_failsafes(gap_us);
  apply_failsafe_action();

  if (armed() && mode_ == Mode::kLand) {
    const EstimatorState& e = est_.state();
    const bool still = e.v_WB_W.norm() < cfg_.land.detect_speed_m_s;
    const bool pushing = sp_p_W_.z() - e.p_WB_W.z() > cfg_.land.detect_error_m;
    if (still && pushing) {
      if (landed_since_us_ == kNever) landed_since_us_ = now_us_;
    } else {
      landed_since_us_ = kNever;
    }
    if ((landed_since_us_ != kNever && now_us_ - landed_since_us_ >= cfg_.land.detect_time_us) ||
        now_us_ - land_start_us_ >= cfg_.land.timeout_us)
      disarm();
  }

  if (armed()) {
    compute_armed(dt_s);
  } else {
    const EstimatorState& e = est_.state();
    if (est_.valid()) vm_.reset(e.p_WB_W, e.v_WB_W);
    f_v_applied_W_.setZero();
    thrust_prev_N_ = 0.0;
  }
  fill_state();
  return out_;
}

void VehicleController::compute_armed(double dt) {
  const EstimatorState& e = est_.state();
  const Vec3& p_r = e.p_WB_W;
  const Vec3& v_r = e.v_WB_W;

  // Yaw setpoint slews toward the target (shortest way).
  const double dyaw = wrap_pi(yaw_target_ - yaw_sp_);
  const double max_dyaw = cfg_.hold.max_yaw_rate_rad_s * dt;
  yaw_sp_ = wrap_pi(yaw_sp_ + std::clamp(dyaw, -max_dyaw, max_dyaw));

  Vec3 p_ref = p_r;
  f_v_applied_W_.setZero();
  switch (mode_) {
    case Mode::kHold:
      sp_p_W_ += clamp_norm(target_p_W_ - sp_p_W_, cfg_.hold.max_speed_m_s * dt);
      p_ref = sp_p_W_;
      vm_.reset(p_r, v_r);
      break;
    case Mode::kInteraction: {
      f_v_applied_W_ = fl_.limit(f_v_cmd_W_, fo_.f_ext_hat_W(), dt);
      const StepStatus st = vm_.step({p_r, v_r, f_v_applied_W_, target_p_W_}, dt);
      if (st != StepStatus::kOk) {
        bump(Counter::kOutputNonFinite);
        non_finite_event_ = true;
        return;  // last commands are repeated
      }
      p_ref = vm_.p_W();  // eq. 20: p_r* := p_v
      break;
    }
    case Mode::kLand:
      sp_p_W_.z() =
          std::min(sp_p_W_.z() + cfg_.land.speed_m_s * dt, p_r.z() + 2.0 * cfg_.land.detect_error_m);
      p_ref = sp_p_W_;
      vm_.reset(p_r, v_r);
      break;
    case Mode::kIdle: return;
  }

  const Vec3 u = imp_.force(p_r, v_r, p_ref, Vec3::Zero());  // eq. 18
  const ThrustAttitude ta = thrust_.solve(u, yaw_sp_);       // eq. 16
  out_.thrust_flags = ta.flags;
  if (ta.flags & thrust_flags::kSingular) bump(Counter::kThrustSingular);
  if (ta.flags &
      (thrust_flags::kTiltLimited | thrust_flags::kThrustClampedHigh | thrust_flags::kThrustClampedLow))
    bump(Counter::kThrustLimited);
  // The attitude integral runs only while the thrust could carry the vehicle (airborne), so floor
  // contact before take-off does not wind it up.
  const bool airborne = ta.thrust_N > 0.5 * cfg_.mass_kg * cfg_.gravity_m_s2;
  const Vec3 M_B = att_.moments(e.q_WB, e.omega_B, ta.q_WB_des, dt, airborne);
  const MixerOutput mix = mixer_.mix(ta.thrust_N, M_B);
  out_.mixer_flags = mix.flags;
  if (mix.flags != 0) bump(Counter::kMixerSaturated);

  const bool finite = (ta.flags & thrust_flags::kNonFinite) == 0 && all_finite(M_B) &&
                      mix.rotor_thrust_N.allFinite() && all_finite(ta.u_applied_W);
  if (!finite) {
    bump(Counter::kOutputNonFinite);
    non_finite_event_ = true;
    return;  // last finite commands are repeated
  }
  for (size_t i = 0; i < 4; ++i) last_cmd_[i] = mixer_.esc_command(mix.rotor_thrust_N[static_cast<int>(i)]);
  thrust_prev_N_ = mix.wrench_achieved[0];
}

}  // namespace hil::control
