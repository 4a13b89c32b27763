#include "hil/control/failsafe.hpp"

namespace hil::control {

std::string_view reason_name(FailsafeReason r) {
  switch (r) {
    case FailsafeReason::kNone: return "none";
    case FailsafeReason::kImuSilence: return "imu_silence";
    case FailsafeReason::kMocapSilence: return "mocap_silence";
    case FailsafeReason::kEscOffline: return "esc_offline";
    case FailsafeReason::kNonFinite: return "non_finite";
    case FailsafeReason::kNodeStatusMissing: return "node_status_missing";
    case FailsafeReason::kImuStuck: return "imu_stuck";
    case FailsafeReason::kMocapStuck: return "mocap_stuck";
    case FailsafeReason::kRotorLost: return "rotor_lost";
  }
  return "unknown";
}

std::string_view action_name(FailsafeAction a) {
  switch (a) {
    case FailsafeAction::kNone: return "none";
    case FailsafeAction::kHold: return "hold";
    case FailsafeAction::kLand: return "land";
    case FailsafeAction::kDisarm: return "disarm";
  }
  return "unknown";
}

void FailsafeLatch::update(FailsafeReason r, bool condition, int64_t now_us) {
  Slot& s = slots_[static_cast<size_t>(r)];
  if (condition) {
    s.active = true;
    s.clearing = false;
    return;
  }
  if (!s.active) return;
  if (!s.clearing) {
    s.clearing = true;
    s.false_since_us = now_us;
  }
  if (now_us - s.false_since_us >= clear_us_) {
    s.active = false;
    s.clearing = false;
  }
}

uint32_t FailsafeLatch::active_mask() const {
  uint32_t m = 0;
  for (int i = 1; i < kFailsafeReasonCount; ++i)
    if (slots_[static_cast<size_t>(i)].active) m |= 1u << i;
  return m;
}

FailsafeReason FailsafeLatch::worst() const {
  FailsafeReason best = FailsafeReason::kNone;
  for (int i = 1; i < kFailsafeReasonCount; ++i) {
    const auto r = static_cast<FailsafeReason>(i);
    if (slots_[static_cast<size_t>(i)].active && action_of(r) > action_of(best)) best = r;
  }
  return best;
}

}  // namespace hil::control
