// hil preflight: listens to a vehicle bus, lists every node, and checks that each node the controller
// needs is there and ready, by the same rule the controller applies before it arms
// (hil/control/node_check.hpp), plus the bus load and the CAN error counters.
//
// Procedure (run_preflight): open the bus (error frames on), listen for `listen_us` of wall-clock
// time; for every node whose NodeStatus is heard, ask uavcan.protocol.GetNodeInfo once (again after
// 1 s if unanswered) as node `own_node_id`; count every frame and its worst-case bus time
// (dronecan/bus_load.hpp) per source node; decode error frames. Then judge (judge_preflight, pure):
//   - the controller and every required node (ground station, IMU, mocap, ESC 0..3): the rule of
//     node_check.hpp with node_status_timeout_us (missing / silent / unhealthy / not operational);
//   - each ESC's uavcan.equipment.esc.Status (esc_index i from esc_base + i) no older than
//     esc_status_timeout_us at the end (the controller's esc_offline rule);
//   - the bus load (frames/s, and bits/s of worst-case stuffed frames at the bit rate, GetNodeInfo
//     traffic excluded since preflight causes it) at most `load_budget` of the bit rate;
//   - no error frames (SocketCAN: bus-off, error-passive/warning, protocol errors; simbus has none);
//   - SocketCAN: the driver's own report of the interface, read by rtnetlink at the end of the
//     window (bus/can_link.hpp, check_can_link): refused when it is down, BUS-OFF or ERROR-PASSIVE,
//     or a controller whose bit rate is not the configured one (timing.bitrate, --bitrate); a
//     warning for ERROR-WARNING and restart-ms 0.
// Every failed check is one Problem naming the node (role and ID) or the bus.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "hil/bus/can_link.hpp"
#include "hil/control/node_check.hpp"
#include "hil/dronecan/bus_load.hpp"
#include "hil/preset/nodes.hpp"

namespace hil::harness {

struct PreflightOptions {
  std::string bus;
  int64_t listen_us = 3'000'000;
  uint8_t own_node_id = 126;  ///< preflight's node ID for the GetNodeInfo requests
  bool fd = false;
  dronecan::BusTiming timing{};
  double load_budget = dronecan::kVehicleBusBudget;
  uint8_t controller = preset::kControllerNode, ground_station = preset::kGroundStationNode,
          imu = preset::kImuNode, mocap = preset::kMocapNode, esc_base = preset::kEscFirstNode;
  int64_t node_status_timeout_us = 3'000'000;  ///< the controller's fs.node_status_timeout
  int64_t esc_status_timeout_us = 250'000;     ///< the controller's fs.esc_timeout
  /// The load the configuration's schedule should put on the bus (dronecan::vehicle_schedule of the
  /// nodes above at the default rates: `hil bus-load`), printed beside the measured one; not judged.
  std::optional<double> schedule_utilisation;
};

/// What was seen of one node.
struct NodeSeen {
  uint8_t id = 0;
  bool status_seen = false;
  int64_t status_age_us = 0;  ///< at the end of the listening window
  uint8_t health = 0, mode = 0;
  uint32_t uptime_s = 0;
  uint64_t status_count = 0;
  uint64_t frames = 0;
  double bus_time_us = 0;  ///< worst-case bus time of its frames (GetNodeInfo excluded)
  bool info = false;       ///< GetNodeInfo answered
  std::string name;
  std::string software;                      ///< "major.minor"
  std::string hardware;                      ///< "major.minor"
  std::optional<int64_t> esc_status_age_us;  ///< esc.Status from this node, at the end
};

struct BusObservation {
  int64_t window_us = 0;
  uint64_t frames = 0;
  double bus_time_us = 0;
  uint64_t error_frames = 0;
  bool bus_off = false, error_passive = false, error_warning = false;
  int max_tx_errors = -1, max_rx_errors = -1;  ///< -1: no counters reported
  uint64_t rx_overrun = 0;
  std::array<NodeSeen, 128> nodes{};     ///< by node ID (index 0 unused)
  std::optional<bus::CanLinkInfo> link;  ///< SocketCAN: the driver's report (none on simbus)
};

struct Problem {
  std::string subject;  ///< "esc1 (21)", "bus"
  std::string what;     ///< "missing: no NodeStatus heard"
};

struct PreflightResult {
  BusObservation obs;
  std::vector<Problem> problems;
  std::vector<std::string> warnings;  ///< what does not fail preflight but should be known
  double frames_per_s = 0, utilisation = 0;
  [[nodiscard]] bool ok() const { return problems.empty(); }
};

/// Listens and judges. Throws std::runtime_error when the bus cannot be opened.
PreflightResult run_preflight(const PreflightOptions& options);

/// The checks above on an observation (pure; tests feed it directly).
PreflightResult judge_preflight(const PreflightOptions& options, const BusObservation& obs);

/// The table and the verdict, for the terminal.
std::string preflight_report(const PreflightOptions& options, const PreflightResult& r);

}  // namespace hil::harness
