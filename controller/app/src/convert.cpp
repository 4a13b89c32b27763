#include "hil/controller_node/convert.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <type_traits>

namespace hil::controller_node {

namespace {
control::Vec3 vec(const std::array<float, 3>& a) noexcept {
  return {static_cast<double>(a[0]), static_cast<double>(a[1]), static_cast<double>(a[2])};
}
std::array<float, 3> arr(const control::Vec3& v) noexcept {
  return {static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z())};
}
}  // namespace

control::ImuSample to_control(const dronecan::ImuSample& m) noexcept {
  return {m.timestamp_us, vec(m.angular_velocity_B), vec(m.specific_force_B)};
}

control::MocapPose to_control(const dronecan::MocapPose& m) noexcept {
  control::MocapPose p;
  p.t_capture_us = m.timestamp_us;
  p.p_WB_W_m = vec(m.p_WB_W);
  p.q_WB = control::Quat(m.q_WB[0], m.q_WB[1], m.q_WB[2], m.q_WB[3]);  // (w, x, y, z)
  return p;
}

control::EscStatus to_control(const dronecan::EscStatus& m) noexcept {
  control::EscStatus s;
  s.esc_index = m.esc_index;
  s.error_count = m.error_count;
  s.voltage_V = m.voltage;
  s.current_A = m.current;
  s.temperature_K = m.temperature;
  s.rpm = m.rpm;
  return s;
}

control::NodeStatusSeen to_control(const dronecan::NodeStatus& m, uint8_t source_node_id) noexcept {
  return {source_node_id, m.health, m.mode, m.uptime_sec};
}

CommandConversion to_control(const dronecan::InteractionCommand& m, uint8_t source_node_id,
                             bool armed_now) noexcept {
  CommandConversion r;
  control::InteractionCommand& c = r.cmd;
  c.source_node_id = source_node_id;
  switch (m.action) {
    case dronecan::InteractionCommand::Action::kArm: c.arm = true; break;
    case dronecan::InteractionCommand::Action::kDisarm: c.arm = false; break;
    case dronecan::InteractionCommand::Action::kNone: c.arm = armed_now; break;
  }
  c.mode = static_cast<control::Mode>(m.mode);  // same codes; the decoder rejects codes > 3
  for (int i = 0; i < 3; ++i) {
    float f = m.f_v_W[static_cast<std::size_t>(i)];
    if (std::isnan(f)) {
      f = 0.0f;
      r.f_v_nan_zeroed = true;
    }
    c.f_v_W_N[i] = f;
  }
  c.p_ref_W_m = vec(m.p_ref_W);
  c.yaw_ref_rad = m.yaw_ref;
  c.contact_force_limit_N = m.contact_force_limit;  // 0 = no bound, as on the wire
  return r;
}

// The library's failsafe reasons and actions are the wire's types (hil/dronecan/failsafe_codes.hpp):
// no conversion, nothing to check here.
static_assert(std::is_same_v<control::FailsafeReason, dronecan::InteractionState::FailsafeReason>);
static_assert(std::is_same_v<control::FailsafeAction, dronecan::InteractionState::FailsafeAction>);

dronecan::InteractionState to_dronecan(const control::InteractionStateOut& s) noexcept {
  dronecan::InteractionState m;
  m.timestamp_us = s.t_us;
  m.mode = static_cast<dronecan::InteractionMode>(s.mode);
  m.armed = s.armed;
  m.failsafe_action = s.failsafe_action;
  m.failsafe_reason = s.failsafe_reason;
  m.p_v_W = arr(s.p_v_W);
  m.v_v_W = arr(s.v_v_W);
  m.f_ext_W = arr(s.f_ext_hat_W);
  return m;
}

dronecan::RawCommand to_raw_command(const std::array<int16_t, 4>& esc_cmd) noexcept {
  dronecan::RawCommand r;
  r.count = 4;
  for (std::size_t i = 0; i < 4; ++i) r.cmd[i] = esc_cmd[i];
  return r;
}

uint8_t to_node_health(control::Health h) noexcept {
  return static_cast<uint8_t>(h);  // same codes: OK, WARNING, ERROR, CRITICAL
}

uint16_t vendor_status_code(control::Mode mode, bool armed, uint32_t active_reasons_mask,
                            uint64_t rejections_since_last) noexcept {
  const uint32_t reasons = (active_reasons_mask >> 1) & 0x1FU;  // bit r (r = 1..5) -> bit r-1
  const uint32_t rejected = static_cast<uint32_t>(std::min<uint64_t>(rejections_since_last, 255));
  return static_cast<uint16_t>((static_cast<uint32_t>(mode) & 0x3U) | (armed ? 0x4U : 0U) | (reasons << 3) |
                               (rejected << 8));
}

}  // namespace hil::controller_node
