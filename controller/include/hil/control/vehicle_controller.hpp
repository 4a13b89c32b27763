// VehicleController: the whole cascade (docs/controller.md) behind plain input and output structs.
// The hil-controller binary converts DroneCAN messages into these structs and back; nothing here
// knows about the bus, a clock or a file.
//
// Cascade per IMU sample (step):
//   estimator (estimator.hpp) → mode logic → virtual mass (eq. 20, virtual_mass.hpp; interaction
//   mode only) → position impedance (eq. 18, impedance.hpp) → thrust/attitude map (eq. 16,
//   thrust_attitude.hpp) → attitude control (attitude_control.hpp) → mixer and ESC map (eq. 12,
//   mixer.hpp); force observer (eq. 19) and optional force limit (force_observer.hpp).
//
// Time. The only clock is the IMU timestamp ("sensor time", int64 µs). Messages without their own
// timestamp (ESC Status, NodeStatus, commands) are stamped with the timestamp of the newest IMU
// sample received before them (in lockstep this is exact; on a vehicle it is within one IMU period).
// Mocap poses carry their capture time, in the same time base.
//
// Exactly one ControlOutput per IMU sample, including rejected samples (then the last commands are
// repeated, zeros while disarmed). ESC commands are int14 values in [0, 8191], all zero while
// disarmed; while armed never below the idle command of rotor.omega_min_armed.
//
// Modes:
//   kIdle         disarmed: ESC zeros; estimator and observer keep running.
//   kHold         position hold (take-off, hover): p_r* is a setpoint that starts at the vehicle's
//                 position when the mode is entered and slews toward the commanded p_ref at
//                 hold.max_speed; yaw slews to yaw_ref at hold.max_yaw_rate. The virtual mass is NOT
//                 in the loop: it is re-initialised to the vehicle's estimated state every step, so
//                 that switching to interaction is bumpless (and take-off behaves like a plain
//                 position controller, not like a mass that the vehicle first has to drag along).
//   kInteraction  eq. 20: p_r* = p_v, the virtual mass driven by the commanded f_v (clamped per axis
//                 to vm.f_v_max, then the force limit); anchors (vm.*.anchor) pull toward p_ref.
//                 On entry p_v, v_v = the vehicle's estimated p_r, v_r (bumpless).
//   kLand         x, y held where the mode was entered; the z setpoint descends at land.speed
//                 (starting at the vehicle's z, kept at most 2·land.detect_error below it). Landed —
//                 |v| < land.detect_speed while the setpoint is > land.detect_error below the vehicle
//                 for land.detect_time — or land.timeout ⇒ disarm.
//
// Failsafes (failsafe.hpp has the table; defaults in brackets, all in sensor time):
//   IMU silence        a gap between IMU timestamps > fs.imu_timeout [50 ms] (seen at the next
//                      sample), or check_imu_silence(now) with now − last IMU > fs.imu_timeout
//                      ⇒ disarm. Triggers at the first sample/check past the bound.
//   mocap silence      at an IMU sample, newest capture time older than fs.mocap_timeout [100 ms],
//                      or no pose yet ⇒ land. Triggers at the first IMU sample past the bound.
//   ESC offline        at an IMU sample, some ESC's Status not received for > fs.esc_timeout
//                      [250 ms] (or never) ⇒ land.
//   non-finite         any non-finite field in any input (the message is dropped and counted) or a
//                      non-finite intermediate/output (the last finite commands are repeated) ⇒ land.
//   NodeStatus missing a required node (ground station, IMU, mocap, ESC 0..3; if
//                      nodes.require_node_status) not heard for > fs.node_status_timeout [3 s] (or
//                      never) ⇒ hold position.
//   IMU stuck          every channel of the IMU sample bit-identical to the previous sample's, for
//                      fs.imu_stuck_time [0.1 s] of sample time ⇒ disarm.
//   mocap stuck        every pose bit-identical to the previous pose for fs.mocap_stuck_time [0.1 s]
//                      of capture time ⇒ land. From then on the frozen poses are not fused (counted
//                      as mocap_stuck) and do not count as fresh, so mocap silence follows.
//   rotor lost         armed, an ESC's Status reports a speed below fs.rotor_lost_ratio [0.5] of the
//                      speed the controller commands it (ω_max · cmd / 8191), in every Status for
//                      fs.rotor_lost_time [0.1 s] ⇒ disarm (a quadrotor does not fly on three rotors).
//   Each reason clears once its condition has been false for fs.clear_time [1 s] continuously.
//   Actions are applied when armed and only ever escalate: hold < land < disarm. A failsafe mode
//   stays after its reason cleared; the ground station then commands a mode (accepted only when no
//   reason is active). While a failsafe mode is in force, commands are rejected (kCmdFailsafeActive)
//   unless they disarm, ask to land, or no reason is active any more.
//
// Commands: only from nodes.ground_station; others are rejected and counted, never acted on. arm=false
// disarms (always accepted from the ground station). Arming needs health: a valid estimate, no active
// failsafe reason, every ESC's Status fresh and (if nodes.require_node_status) every required node
// meeting the rule of node_check.hpp — NodeStatus within fs.node_status_timeout, health OK, mode
// OPERATIONAL — the rule `hil preflight` checks too.
// Arming enters kHold at the current position; the command's mode is then applied. A command that does
// not disarm is rejected (kCmdBadForceLimit) if its contact-force limit is negative, or > 0 while the
// gains cannot limit (K_p^r or K_p^v zero on an axis); once accepted it sets the operator's bound.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

#include "hil/control/attitude_control.hpp"
#include "hil/control/estimator.hpp"
#include "hil/control/failsafe.hpp"
#include "hil/control/force_observer.hpp"
#include "hil/control/impedance.hpp"
#include "hil/control/mixer.hpp"
#include "hil/control/node_check.hpp"
#include "hil/control/params.hpp"
#include "hil/control/thrust_attitude.hpp"
#include "hil/control/virtual_mass.hpp"

namespace hil::control {

enum class Mode : uint8_t { kIdle = 0, kHold = 1, kInteraction = 2, kLand = 3 };
std::string_view mode_name(Mode m);

/// One IMU sample (gyro and accelerometer at the CoG, body FRD).
struct ImuSample {
  int64_t t_us = 0;                  ///< sample time, the controller's clock
  Vec3 gyro_B_rad_s = Vec3::Zero();  ///< angular rate
  Vec3 accel_B_m_s2 = Vec3::Zero();  ///< specific force (reads (0, 0, −g) at rest, level)
};

/// One mocap pose of the body origin.
struct MocapPose {
  int64_t t_capture_us = 0;  ///< capture time, in the IMU's time base
  Vec3 p_WB_W_m = Vec3::Zero();
  Quat q_WB = Quat::Identity();  ///< (w, x, y, z); normalised here (norm must be within 0.1 of 1)
};

/// ESC status (uavcan.equipment.esc.Status): only freshness and finiteness are used.
struct EscStatus {
  uint8_t esc_index = 0;  ///< 0..3 (ESC i drives rotor i)
  uint32_t error_count = 0;
  float voltage_V = 0.0f;
  float current_A = 0.0f;
  float temperature_K = 0.0f;
  int32_t rpm = 0;
};

/// Interaction command from the ground station.
struct InteractionCommand {
  uint8_t source_node_id = 0;     ///< the DroneCAN source node of the transfer
  bool arm = false;               ///< false ⇒ disarm
  Mode mode = Mode::kHold;        ///< requested mode while armed (kIdle with arm = true is invalid)
  Vec3 f_v_W_N = Vec3::Zero();    ///< operator force on the virtual mass (interaction mode)
  Vec3 p_ref_W_m = Vec3::Zero();  ///< hold target; anchor reference in interaction mode
  double yaw_ref_rad = 0.0;       ///< ZYX yaw setpoint
  /// The operator's bound on the sustained contact force |f_ext| [N], ≥ 0; 0 = none (fl.max_force
  /// still applies; the smaller bound wins). See ForceLimit::set_operator_bound.
  double contact_force_limit_N = 0.0;
};

/// A NodeStatus seen on the bus.
struct NodeStatusSeen {
  uint8_t node_id = 0;
  uint8_t health = 0;  ///< DroneCAN: 0 OK, 1 WARNING, 2 ERROR, 3 CRITICAL
  uint8_t mode = 0;
  uint32_t uptime_s = 0;
};

/// DroneCAN NodeStatus health codes, from the demanded failsafe action.
enum class Health : uint8_t { kOk = 0, kWarning = 1, kError = 2, kCritical = 3 };

/// What the binary publishes as the interaction state.
struct InteractionStateOut {
  int64_t t_us = 0;
  Mode mode = Mode::kIdle;
  bool armed = false;
  FailsafeReason failsafe_reason = FailsafeReason::kNone;  ///< most severe active reason
  FailsafeAction failsafe_action = FailsafeAction::kNone;  ///< its action
  uint32_t active_reasons = 0;                             ///< bit (1 << reason) per active reason
  Vec3 p_v_W = Vec3::Zero();                               ///< virtual mass position [m]
  Vec3 v_v_W = Vec3::Zero();                               ///< virtual mass velocity [m/s]
  Vec3 f_ext_hat_W = Vec3::Zero();                         ///< eq. 19 estimate [N]
  Vec3 f_v_applied_W = Vec3::Zero();                       ///< f_v after clamp and force limit [N]
  bool force_limit_active = false;
};

struct ControlOutput {
  std::array<int16_t, 4> esc_cmd{};  ///< RawCommand cmd[i] for ESC i, in [0, 8191]
  InteractionStateOut state;
  Health health = Health::kError;
  uint8_t thrust_flags = 0;  ///< thrust_attitude.hpp thrust_flags of this step
  uint8_t mixer_flags = 0;   ///< mixer.hpp mixer_flags of this step
};

/// Every rejection and every counted event.
enum class Counter : uint8_t {
  kImuNonFinite,
  kImuTimeNotIncreasing,
  kImuGap,
  kMocapNonFinite,
  kMocapBadQuaternion,
  kMocapTooOld,
  kMocapOutOfOrder,
  kMocapStuck,
  kEscStatusBadIndex,
  kEscStatusNonFinite,
  kCmdForeignSource,
  kCmdNonFinite,
  kCmdBadMode,
  kCmdArmUnhealthy,
  kCmdFailsafeActive,
  kCmdBadForceLimit,
  kFvClamped,
  kThrustSingular,
  kThrustLimited,
  kMixerSaturated,
  kOutputNonFinite,
  kCount
};
std::string_view counter_name(Counter c);

enum class CommandResult : uint8_t {
  kAccepted = 0,
  kForeignSource,
  kNonFinite,
  kBadMode,
  kArmUnhealthy,
  kFailsafeActive,
  kBadForceLimit,
};

class VehicleController {
 public:
  /// Throws std::invalid_argument naming the field (see make_config()).
  explicit VehicleController(const ControllerConfig& config);

  /// One control cycle. Returns a reference to an internal buffer valid until the next call.
  const ControlOutput& step(const ImuSample& imu);
  void on_mocap(const MocapPose& pose);
  void on_esc_status(const EscStatus& status);
  CommandResult on_command(const InteractionCommand& cmd);
  void on_node_status(const NodeStatusSeen& status);
  /// Applies a configuration that differs from config() only in parameters that are safe in flight
  /// (params.hpp, HIL_CONTROL_PARAMS_SAFE_IN_FLIGHT), keeping the state: the virtual mass keeps its
  /// position and velocity, the force limit its integrator and the operator's bound; estimator,
  /// failsafes, mode and setpoints are untouched. The next step() uses the new gains. The shell
  /// calls it between two control cycles. Returns false and changes nothing if the force limit
  /// refuses the new gains (ForceLimit::retune). Does not throw for a config make_config() built.
  bool retune(const ControllerConfig& config);
  /// IMU-silence watchdog for the shell: now_us in sensor time (e.g. the capture time of the newest
  /// mocap pose). Returns the output to publish (disarmed, zeros) if the IMU is silent for longer
  /// than fs.imu_timeout, nullptr otherwise.
  const ControlOutput* check_imu_silence(int64_t now_us);

  bool healthy() const;
  bool armed() const { return mode_ != Mode::kIdle; }
  Mode mode() const { return mode_; }
  const EstimatorState& estimate() const { return est_.state(); }
  const FailsafeLatch& failsafe() const { return latch_; }
  uint64_t count(Counter c) const { return counters_[static_cast<size_t>(c)]; }
  const std::array<uint64_t, static_cast<size_t>(Counter::kCount)>& counters() const { return counters_; }
  const ControlOutput& last_output() const { return out_; }
  const ControllerConfig& config() const { return cfg_; }

 private:
  static constexpr int64_t kNever = INT64_MIN / 4;
  static constexpr int64_t kPending = INT64_MIN / 4 + 1;  // seen before the first IMU sample

  void bump(Counter c) { ++counters_[static_cast<size_t>(c)]; }
  void stamp(int64_t& slot) const { slot = have_imu_ ? now_us_ : kPending; }
  bool fresh(int64_t seen_us, int64_t timeout_us) const {
    return seen_us != kNever && now_us_ - seen_us <= timeout_us;
  }
  void evaluate_failsafes(int64_t gap_us);
  void apply_failsafe_action();
  void enter_mode(Mode m, bool from_failsafe);
  void disarm();
  void compute_armed(double dt_s);
  void fill_state();
  double current_yaw() const;

  ControllerConfig cfg_;
  Estimator est_;
  VirtualMass vm_;
  PositionImpedance imp_;
  ThrustAttitudeMap thrust_;
  AttitudeControl att_;
  Mixer mixer_;
  ForceObserver fo_;
  ForceLimit fl_;
  FailsafeLatch latch_;

  Mode mode_ = Mode::kIdle;
  FailsafeAction forced_ = FailsafeAction::kNone;  // most severe action the failsafe applied
  bool have_imu_ = false;
  int64_t now_us_ = 0;
  int64_t last_imu_us_ = 0;
  int64_t last_mocap_capture_us_ = kNever;
  std::array<int64_t, 4> esc_seen_us_{kNever, kNever, kNever, kNever};
  // Required nodes: 0 ground station, 1 IMU, 2 mocap, 3..6 ESC 0..3.
  std::array<int64_t, 7> node_seen_us_{kNever, kNever, kNever, kNever, kNever, kNever, kNever};
  std::array<uint8_t, 7> node_health_{};
  std::array<uint8_t, 7> node_mode_{};
  bool non_finite_event_ = false;
  // Stuck sensors and lost rotors (the first sample of a run of identical ones; kNever: none).
  bool have_prev_imu_ = false;
  Vec3 prev_gyro_ = Vec3::Zero();
  Vec3 prev_accel_ = Vec3::Zero();
  int64_t imu_same_since_us_ = kNever;
  bool have_prev_pose_ = false;
  Vec3 prev_pose_p_ = Vec3::Zero();
  Quat prev_pose_q_ = Quat::Identity();
  int64_t prev_pose_t_us_ = 0;
  int64_t mocap_same_since_us_ = kNever;  // capture times
  bool mocap_stuck_ = false;
  std::array<int64_t, 4> rotor_low_since_us_{kNever, kNever, kNever, kNever};

  // Setpoints and the operator's references.
  Vec3 target_p_W_ = Vec3::Zero();
  double yaw_target_ = 0.0;
  Vec3 f_v_cmd_W_ = Vec3::Zero();
  Vec3 sp_p_W_ = Vec3::Zero();
  double yaw_sp_ = 0.0;
  Vec3 f_v_applied_W_ = Vec3::Zero();
  int64_t land_start_us_ = 0;
  int64_t landed_since_us_ = kNever;
  double thrust_prev_N_ = 0.0;  // collective thrust the mixer made last step (acts over this interval)

  std::array<int16_t, 4> last_cmd_{};
  ControlOutput out_;
  std::array<uint64_t, static_cast<size_t>(Counter::kCount)> counters_{};
};

}  // namespace hil::control
