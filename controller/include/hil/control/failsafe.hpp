// Failsafe reasons, actions and the latch that turns conditions into demanded actions.
//
// The reasons, their codes, the action each demands and the condition that raises it are the one
// table of the wire (hil/dronecan/failsafe_codes.hpp, from hil.interaction.State; docs/reference.md
// lists it): FailsafeReason and FailsafeAction below are that table's types, action_of() its lookup,
// so the controller, the wire and the harness cannot disagree. The bounds are parameters of the table
// (fs.*, params.hpp), all in sensor time, i.e. the IMU timestamps (see VehicleController).
//
// Actions are ordered by severity: none < hold position < land < disarm. Each reason demands one
// action; the demanded action is the most severe of the active reasons.
//
// Stuck sensors: a real sensor's readings change from one sample to the next by its noise (the
// IMU's gyro noise alone is ~2000 float16 steps near hover; mocap noise ~10 counts of the
// quaternion's int15 and ~5000 float32 steps of position), so a run of bit-identical samples is a
// frozen sensor, not a vehicle at rest. A rotor lost: a quadrotor cannot fly on three rotors, so the
// vehicle stops all of them (disarm) rather than tumble with the others at full speed.
//
// Latching: a reason becomes active at the first evaluation where its condition is true, and clears
// once its condition has been false continuously for fs.clear_time (1 s). Clearing a reason only
// stops it demanding its action; it never reverses an action already taken (see VehicleController:
// a failsafe mode stays until the ground station commands another one).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "hil/dronecan/failsafe_codes.hpp"

namespace hil::control {

using FailsafeReason = dronecan::FailsafeReason;
using FailsafeAction = dronecan::FailsafeAction;
/// Slots of a table indexed by reason code (codes 0..10, including kNone and the retired 6, 7).
inline constexpr int kFailsafeReasonCount = static_cast<int>(dronecan::kFailsafeReasonSlots);

constexpr FailsafeAction action_of(FailsafeReason r) {
  return dronecan::failsafe_action_of(r);
}

/// "imu_silence", ...; "unknown" for a code that is no reason of this controller.
std::string_view reason_name(FailsafeReason r);
/// Every reason this controller raises, in code order (kNone excluded): the table's.
inline constexpr auto kFailsafeReasons = [] {
  std::array<FailsafeReason, std::size(dronecan::kFailsafeReasons)> a{};
  for (std::size_t i = 0; i < a.size(); ++i) a[i] = dronecan::kFailsafeReasons[i].reason;
  return a;
}();
/// "none", "hold", "land", "disarm"; "unknown" for a code beyond them.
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
