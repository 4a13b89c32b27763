// DroneCAN messages <-> the control library's plain structs: the only place where wire types and
// library types meet. Pure functions: no clock, no allocation, no exceptions.
//
// Units and frames are the same on both sides (world NED, body FRD, Hamilton (w, x, y, z), SI, int64
// µs); the conversions change representation only (float -> double, enums), plus the wire rules
// that the library does not know:
// - hil.interaction.Command: `virtual_force_ned` NaN means 0 (the DSDL says so): a NaN component
//   becomes 0 and is reported (f_v_nan_zeroed); ±inf is passed on, for the library to reject.
//   `action` NONE keeps the current arming state, ARM arms, DISARM disarms (the library's `arm` flag);
//   `contact_force_limit` is the operator's bound (0 = none), which the library validates.
// - hil.interaction.State: every failsafe reason of the library has its code on the wire (checked by
//   static_asserts in convert.cpp).
#pragma once

#include <array>
#include <cstdint>

#include "hil/control/vehicle_controller.hpp"
#include "hil/dronecan/hil_types.hpp"
#include "hil/dronecan/standard_types.hpp"

namespace hil::controller_node {

[[nodiscard]] control::ImuSample to_control(const dronecan::ImuSample& m) noexcept;
[[nodiscard]] control::MocapPose to_control(const dronecan::MocapPose& m) noexcept;
[[nodiscard]] control::EscStatus to_control(const dronecan::EscStatus& m) noexcept;
[[nodiscard]] control::NodeStatusSeen to_control(const dronecan::NodeStatus& m,
                                                 uint8_t source_node_id) noexcept;

struct CommandConversion {
  control::InteractionCommand cmd;
  bool f_v_nan_zeroed = false;  ///< a NaN f_v component was read as 0 (wire rule)
};
/// `armed_now`: the controller's arming state, which Action::kNone keeps.
[[nodiscard]] CommandConversion to_control(const dronecan::InteractionCommand& m, uint8_t source_node_id,
                                           bool armed_now) noexcept;

[[nodiscard]] dronecan::InteractionState to_dronecan(const control::InteractionStateOut& s) noexcept;
/// RawCommand of the 4 ESCs (ESC i = cmd[i]).
[[nodiscard]] dronecan::RawCommand to_raw_command(const std::array<int16_t, 4>& esc_cmd) noexcept;

/// NodeStatus health of the library's health.
[[nodiscard]] uint8_t to_node_health(control::Health h) noexcept;

/// The controller's NodeStatus vendor-specific status code (16 bits):
///   bits 0-1  flight mode (0 idle, 1 hold, 2 interaction, 3 land)
///   bit  2    armed
///   bits 3-7  active failsafe reasons: bit 2+r for reason r = 1..5 (imu_silence, mocap_silence,
///             esc_offline, non_finite, node_status_missing); the later reasons (imu_stuck,
///             mocap_stuck, rotor_lost: codes 8..10) have no bit here: State names them, and the
///             health field says how severe the active action is
///   bits 8-15 inputs rejected since the previous NodeStatus (every counted reason), saturated at 255
[[nodiscard]] uint16_t vendor_status_code(control::Mode mode, bool armed, uint32_t active_reasons_mask,
                                          uint64_t rejections_since_last) noexcept;

}  // namespace hil::controller_node
