// The failsafe reasons and actions of hil.interaction.State (bus/dsdl/hil/interaction/20604.State.uavcan):
// one table of code, name, action and meaning, header only, for every process that speaks of them.
//
// The DSDL's constants FAILSAFE_REASON_<NAME> and FAILSAFE_ACTION_<NAME> are the definition of the
// codes; this table is checked against them (tests/harness/test_shared_facts.cpp: the same set of
// constants, each name the lower case of its constant, the same codes). Everything else derives from
// the table: the wire type's enums (hil_types.hpp), the controller's reasons and the action each one
// demands (hil/control/failsafe.hpp uses these enums and action_of() below), the names the harness
// judges and reports by (scenario `reason:`, result.json events) and the table of docs/reference.md.
//
// Codes 6 and 7 were assigned by an earlier version of the State definition and are never reused;
// codes 11..63 are free for future reasons. A decoder keeps any code as it is (forward compatible);
// failsafe_reason_info() is null for a code the table does not hold.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace hil::dronecan {

/// hil.interaction.State.failsafe_action (uint2), ordered by severity.
enum class FailsafeAction : uint8_t { kNone = 0, kHold = 1, kLand = 2, kDisarm = 3 };

/// hil.interaction.State.failsafe_reason (uint6).
enum class FailsafeReason : uint8_t {
  kNone = 0,
  kImuSilence = 1,
  kMocapSilence = 2,
  kEscOffline = 3,
  kNonFinite = 4,
  kNodeStatusMissing = 5,
  kImuStuck = 8,
  kMocapStuck = 9,
  kRotorLost = 10,
};

inline constexpr unsigned kFailsafeReasonBits = 6;
inline constexpr unsigned kFailsafeActionBits = 2;

struct FailsafeActionInfo {
  FailsafeAction action;
  std::string_view name;     ///< "hold"; the DSDL constant is FAILSAFE_ACTION_<NAME upper case>
  std::string_view meaning;  ///< what the controller does
};

inline constexpr FailsafeActionInfo kFailsafeActions[] = {
    {FailsafeAction::kNone, "none", "no failsafe action in force"},
    {FailsafeAction::kHold, "hold", "hold position at the current reference"},
    {FailsafeAction::kLand, "land", "descend and disarm on touchdown (or at land.timeout)"},
    {FailsafeAction::kDisarm, "disarm", "stop every motor at once"},
};

struct FailsafeReasonInfo {
  FailsafeReason reason;
  std::string_view name;       ///< "imu_silence"; the DSDL constant is FAILSAFE_REASON_<NAME upper case>
  FailsafeAction action;       ///< the action the reason demands
  std::string_view condition;  ///< when the controller raises it (parameter keys of the table)
};

/// Every reason (kNone excluded), in code order.
inline constexpr FailsafeReasonInfo kFailsafeReasons[] = {
    {FailsafeReason::kImuSilence, "imu_silence", FailsafeAction::kDisarm,
     "no IMU sample for longer than fs.imu_timeout"},
    {FailsafeReason::kMocapSilence, "mocap_silence", FailsafeAction::kLand,
     "the newest mocap capture older than fs.mocap_timeout, or no pose yet"},
    {FailsafeReason::kEscOffline, "esc_offline", FailsafeAction::kLand,
     "an ESC's Status silent for longer than fs.esc_timeout"},
    {FailsafeReason::kNonFinite, "non_finite", FailsafeAction::kLand,
     "a non-finite input field (the message is dropped) or output (the last finite command is held)"},
    {FailsafeReason::kNodeStatusMissing, "node_status_missing", FailsafeAction::kHold,
     "a required node's NodeStatus silent for longer than fs.node_status_timeout"},
    {FailsafeReason::kImuStuck, "imu_stuck", FailsafeAction::kDisarm,
     "every channel of the IMU sample bit-identical to the previous one for fs.imu_stuck_time"},
    {FailsafeReason::kMocapStuck, "mocap_stuck", FailsafeAction::kLand,
     "every pose bit-identical to the previous one for fs.mocap_stuck_time of capture time"},
    {FailsafeReason::kRotorLost, "rotor_lost", FailsafeAction::kDisarm,
     "armed, an ESC reports less than fs.rotor_lost_ratio of its commanded speed for fs.rotor_lost_time"},
};

/// One more than the largest reason code (a table indexed by code has this many slots).
inline constexpr std::size_t kFailsafeReasonSlots = [] {
  std::size_t n = 1;
  for (const auto& r : kFailsafeReasons)
    n = static_cast<std::size_t>(r.reason) + 1 > n ? static_cast<std::size_t>(r.reason) + 1 : n;
  return n;
}();

/// The table's entry of a reason code; null for kNone and for a code the table does not hold.
constexpr const FailsafeReasonInfo* failsafe_reason_info(unsigned code) {
  for (const auto& r : kFailsafeReasons)
    if (static_cast<unsigned>(r.reason) == code) return &r;
  return nullptr;
}
/// The table's entry of an action code; null for a code beyond kDisarm.
constexpr const FailsafeActionInfo* failsafe_action_info(unsigned code) {
  for (const auto& a : kFailsafeActions)
    if (static_cast<unsigned>(a.action) == code) return &a;
  return nullptr;
}
/// The action reason r demands; kNone for kNone.
constexpr FailsafeAction failsafe_action_of(FailsafeReason r) {
  const FailsafeReasonInfo* i = failsafe_reason_info(static_cast<unsigned>(r));
  return i ? i->action : FailsafeAction::kNone;
}

// The table is what the comments above say it is.
static_assert(
    [] {
      unsigned prev = 0;
      for (const auto& r : kFailsafeReasons) {
        const auto c = static_cast<unsigned>(r.reason);
        if (c <= prev || c >= (1u << kFailsafeReasonBits) || r.action == FailsafeAction::kNone) return false;
        prev = c;
      }
      return true;
    }(),
    "reasons in strictly increasing code order, within uint6, each demanding an action");
static_assert(
    [] {
      for (std::size_t i = 0; i < std::size(kFailsafeActions); ++i)
        if (static_cast<std::size_t>(kFailsafeActions[i].action) != i || i >= (1u << kFailsafeActionBits))
          return false;
      return true;
    }(),
    "actions indexed by their code, within uint2");

}  // namespace hil::dronecan
