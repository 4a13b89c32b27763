// The vehicle's DroneCAN node IDs: the one definition of the defaults both sides of the bus use —
// the controller (its own node ID, hil/controller_node/node.hpp, and the nodes.* parameters it
// listens to, hil/control/param_table.hpp), the plant (the nodes it plays, hil/plant_app/nodes.hpp),
// the bus-load schedule (hil/dronecan/bus_load.hpp) and `hil preflight`. docs/architecture.md,
// "Node IDs", lists them.
#pragma once

#include <cstdint>

namespace hil::preset {

inline constexpr uint8_t kControllerNode = 10;
inline constexpr uint8_t kEscFirstNode = 20;  ///< ESC i (esc_index i, i = 0..3) is kEscFirstNode + i
inline constexpr uint8_t kImuNode = 30;
inline constexpr uint8_t kMocapNode = 31;
inline constexpr uint8_t kGroundStationNode = 40;
inline constexpr uint8_t kWallFtFirstNode = 50;  ///< instrument bus; further walls' sensors from 52
inline constexpr uint8_t kHandFtNode = 51;       ///< instrument bus
inline constexpr int kEscCount = 4;

}  // namespace hil::preset
