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
};
inline constexpr int kFailsafeReasonCount = 6;  // including kNone

enum class FailsafeAction : uint8_t { kNone = 0, kHold = 1, kLand = 2, kDisarm = 3 };

constexpr FailsafeAction action_of(FailsafeReason r) {
  switch (r) {
    case FailsafeReason::kImuSilence: return FailsafeAction::kDisarm;
    case FailsafeReason::kMocapSilence: return FailsafeAction::kLand;
    case FailsafeReason::kEscOffline: return FailsafeAction::kLand;
    case FailsafeReason::kNonFinite: return FailsafeAction::kLand;
    case FailsafeReason::kNodeStatusMissing: return FailsafeAction::kHold;
    case FailsafeReason::kNone: break;
  }
  return FailsafeAction::kNone;
}

std::string_view reason_name(FailsafeReason r);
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
