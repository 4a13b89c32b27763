#include "hil/control/failsafe.hpp"

namespace hil::control {

std::string_view reason_name(FailsafeReason r) {
  if (r == FailsafeReason::kNone) return "none";
  const dronecan::FailsafeReasonInfo* i = dronecan::failsafe_reason_info(static_cast<unsigned>(r));
  return i ? i->name : "unknown";
}

std::string_view action_name(FailsafeAction a) {
  const dronecan::FailsafeActionInfo* i = dronecan::failsafe_action_info(static_cast<unsigned>(a));
  return i ? i->name : "unknown";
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
