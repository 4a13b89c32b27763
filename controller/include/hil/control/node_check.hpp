// The rule a node the controller depends on must meet, shared by VehicleController (it refuses to
// arm otherwise) and `hil preflight` (it lists every node and names the ones that fail it), so that
// the two can never disagree about what "ready to fly" means.
//
// A required node is ready when
//   1. its NodeStatus (uavcan.protocol.NodeStatus, 1 Hz) has been heard, and the newest one is at
//      most `timeout_us` old (DroneCAN's offline timeout is 3 s; the parameter fs.node_status_timeout),
//   2. it reports health OK (0): WARNING, ERROR and CRITICAL all refuse (a node that says something is
//      wrong is not flown on; after take-off the failsafes decide, not this rule),
//   3. it reports mode OPERATIONAL (0): INITIALIZATION, MAINTENANCE, SOFTWARE_UPDATE and OFFLINE refuse.
// The first failing condition is the problem reported. The required nodes are the ground station,
// the IMU, the mocap bridge and ESC 0..3 (nodes.*); the ESCs' own esc.Status freshness (fs.esc_timeout)
// is checked separately, as before, by both users.
//
// Pure functions of their inputs: no clock (the caller passes the age in its own time base: sensor
// time in the controller, wall-clock time in preflight), no allocation.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

namespace hil::control {

enum class NodeProblem : uint8_t {
  kNone = 0,        ///< ready
  kNeverSeen,       ///< no NodeStatus heard
  kSilent,          ///< newest NodeStatus older than the timeout
  kUnhealthy,       ///< health not OK
  kNotOperational,  ///< mode not OPERATIONAL
};
[[nodiscard]] std::string_view problem_name(NodeProblem p) noexcept;

/// The newest NodeStatus of one node as its listener saw it.
struct NodeStatusObservation {
  bool seen = false;
  int64_t age_us = 0;  ///< now − time the newest NodeStatus was received, ≥ 0
  uint8_t health = 0;  ///< DroneCAN health code (0 OK, 1 WARNING, 2 ERROR, 3 CRITICAL)
  uint8_t mode = 0;    ///< DroneCAN mode code (0 OPERATIONAL, 1 INITIALIZATION, ...)
};

/// The rule above.
[[nodiscard]] constexpr NodeProblem check_required_node(const NodeStatusObservation& o,
                                                        int64_t timeout_us) noexcept {
  if (!o.seen) return NodeProblem::kNeverSeen;
  if (o.age_us > timeout_us) return NodeProblem::kSilent;
  if (o.health != 0) return NodeProblem::kUnhealthy;
  if (o.mode != 0) return NodeProblem::kNotOperational;
  return NodeProblem::kNone;
}

/// The nodes the controller requires, in a fixed order (the controller's slot order).
struct RequiredNode {
  std::string_view role;  ///< "ground_station", "imu", "mocap", "esc0".."esc3"
  uint8_t node_id = 0;
};
inline constexpr std::size_t kRequiredNodeCount = 7;
/// Ground station, IMU, mocap, ESC 0..3 (ESC i = esc_base + i).
[[nodiscard]] std::array<RequiredNode, kRequiredNodeCount> required_nodes(uint8_t ground_station, uint8_t imu,
                                                                          uint8_t mocap,
                                                                          uint8_t esc_base) noexcept;

/// DroneCAN names of the codes, for messages: "OK", "WARNING", ...; "OPERATIONAL", "INITIALIZATION", ...
[[nodiscard]] std::string_view health_name(uint8_t health) noexcept;
[[nodiscard]] std::string_view node_mode_name(uint8_t mode) noexcept;

}  // namespace hil::control
