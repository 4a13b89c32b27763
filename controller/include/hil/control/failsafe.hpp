// Failsafe reasons, actions and the latch that turns conditions into demanded actions.
//
// Actions are ordered by severity: none < hold position < land < disarm. Each reason demands one
// action; the demanded action is the most severe of the active reasons. Bounds (defaults of the
// parameter table, all in sensor time, i.e. the IMU timestamps; see VehicleController):
//
//   reason               condition                                              action
//   kImuSilence          no IMU sample for > fs.imu_timeout (50 ms)             disarm
//   kMocapSilence        newest mocap capture older than fs.mocap_timeout       land
//                        (100 ms), or no pose yet
//   kEscOffline          an ESC's Status silent for > fs.esc_timeout (250 ms)   land
//   kNonFinite           a non-finite input field (the message is dropped) or   land
//                        a non-finite output (the last finite command is held)
//   kNodeStatusMissing   a required node's NodeStatus silent for                hold
//                        > fs.node_status_timeout (3 s)
//   kImuStuck            every channel of the IMU sample equal, bit for bit,    disarm
//                        to the previous sample's for fs.imu_stuck_time (0.1 s)
//   kMocapStuck          every pose equal, bit for bit, to the previous one     land
//                        for fs.mocap_stuck_time (0.1 s) of capture time
//   kRotorLost           armed, an ESC reports a speed below fs.rotor_lost_ratio disarm
//                        (0.5) of the speed it is commanded, for
//                        fs.rotor_lost_time (0.1 s)
//
// Stuck sensors: a real sensor's readings change from one sample to the next by its noise (the
// IMU's gyro noise alone is ~2000 float16 steps near hover; mocap noise ~10 counts of the
// quaternion's int15 and ~5000 float32 steps of position), so a run of bit-identical samples is a
// frozen sensor, not a vehicle at rest. A rotor lost: a quadrotor cannot fly on three rotors, so the
// vehicle stops all of them (disarm) rather than tumble with the others at full speed.
//
// Codes are those of the wire (hil.interaction.State.failsafe_reason): 6 and 7 are the wire's
// command_timeout and other, which this controller does not raise; the new reasons take 8, 9, 10.
// tests/controller/test_failsafe_codes.cpp keeps these, the wire's enum, the DSDL constants and the
// harness's names equal.
//
// Latching: a reason becomes active at the first evaluation where its condition is true, and clears
// once its condition has been false continuously for fs.clear_time (1 s). Clearing a reason only
// stops it demanding its action; it never reverses an action already taken (see VehicleController:
// a failsafe mode stays until the ground station commands another one).
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

namespace hil::control {

enum class FailsafeReason : uint8_t {
  kNone = 0,
  kImuSilence = 1,
  kMocapSilence = 2,
  kEscOffline = 3,
  kNonFinite = 4,
  kNodeStatusMissing = 5,
  // 6 and 7: reserved on the wire (command_timeout, other); never raised here.
  kImuStuck = 8,
  kMocapStuck = 9,
  kRotorLost = 10,
};
inline constexpr int kFailsafeReasonCount = 11;  // codes 0..10, including kNone and the unused 6, 7

enum class FailsafeAction : uint8_t { kNone = 0, kHold = 1, kLand = 2, kDisarm = 3 };

constexpr FailsafeAction action_of(FailsafeReason r) {
  switch (r) {
    case FailsafeReason::kImuSilence: return FailsafeAction::kDisarm;
    case FailsafeReason::kMocapSilence: return FailsafeAction::kLand;
    case FailsafeReason::kEscOffline: return FailsafeAction::kLand;
    case FailsafeReason::kNonFinite: return FailsafeAction::kLand;
    case FailsafeReason::kNodeStatusMissing: return FailsafeAction::kHold;
    case FailsafeReason::kImuStuck: return FailsafeAction::kDisarm;
    case FailsafeReason::kMocapStuck: return FailsafeAction::kLand;
    case FailsafeReason::kRotorLost: return FailsafeAction::kDisarm;
    case FailsafeReason::kNone: break;
  }
  return FailsafeAction::kNone;
}

/// "imu_silence", ...; "unknown" for a code that is no reason of this controller.
std::string_view reason_name(FailsafeReason r);
/// Every reason this controller raises, in code order (kNone excluded).
inline constexpr FailsafeReason kFailsafeReasons[] = {
    FailsafeReason::kImuSilence, FailsafeReason::kMocapSilence,      FailsafeReason::kEscOffline,
    FailsafeReason::kNonFinite,  FailsafeReason::kNodeStatusMissing, FailsafeReason::kImuStuck,
    FailsafeReason::kMocapStuck, FailsafeReason::kRotorLost};
std::string_view action_name(FailsafeAction a);

class FailsafeLatch {
 public:
  explicit FailsafeLatch(int64_t clear_us) : clear_us_(clear_us) {}

  /// Reports the condition of reason r at sensor time now_us.
  void update(FailsafeReason r, bool condition, int64_t now_us);

  bool active(FailsafeReason r) const { return slot(r).active; }
  /// Bit (1 << reason) for each active reason.
  uint32_t active_mask() const;
  /// The active reason with the most severe action (ties: the lower enum value).
  FailsafeReason worst() const;
  FailsafeAction demanded() const { return action_of(worst()); }
  void reset() { slots_ = {}; }

 private:
  struct Slot {
    bool active = false;
    bool clearing = false;
    int64_t false_since_us = 0;
  };
  const Slot& slot(FailsafeReason r) const { return slots_[static_cast<size_t>(r)]; }
  int64_t clear_us_;
  std::array<Slot, kFailsafeReasonCount> slots_{};
};

}  // namespace hil::control
