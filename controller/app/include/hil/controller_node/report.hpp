// hil-controller's exit report: every counter of the node, the library, the DroneCAN receiver and
// the transport, as JSON (--report FILE) and as a short text summary (stderr). Built at exit only
// (it allocates); the file is written atomically (temporary file in the same folder, fsync, rename),
// so a reader never sees a half-written report.
//
// JSON layout (keys are stable; the harness reads them):
//   program, version, bus, node_id, params, fd, spin_us, spin_policy, cpus (the CPUs it may run on,
//   "0,1"), exit_reason, wall_time_s,
//   cycles                 control cycles run (= IMU samples answered)
//   raw_commands_sent      RawCommand transfers (cycles + watchdog + the final zero command)
//   rejections_total       sum of every rejection counter below
//   final_state            {t_us, mode, armed, failsafe_reason, failsafe_action, active_reasons[]}
//   node                   {NodeCounter names: imu_cycles, ..., cmd_repeated, imu_foreign_source, ...}
//   controller             {the library's counter names: imu_non_finite, ..., cmd_foreign_source, ...}
//   dronecan_rx            {RxStatus keys (accepted, complete, crc_mismatch, ...), abandoned, evicted}
//   dronecan_decode        {DecodeStatus keys: ok, truncated, ...}
//   transport              {bus counter names: tx_frames, rx_frames, rx_overrun, ...}
//   timing                 {frames, sampled_frames, sample_every, busy_s (sampled compute time
//                          extrapolated to every frame), cycle_us {sampled, mean, median, p99, max}
//                          (a control cycle's last frame: decode, control step, encode, send),
//                          cpu_user_s, cpu_sys_s (getrusage: compute plus waiting and spinning)}
//   link                   SocketCAN: the interface as the driver reported it at the start and how
//                          its counters moved until the end (bus::can_link_json: state, berr,
//                          bitrate, restart_ms, mtu, txqueuelen, during_run {rx_errors,
//                          rx_over_errors, bus_off, restarts, ...}); null on simbus
//   link_events            a controller's state changes seen while running (bus::CanLinkMonitor):
//                          {polls, bus_off_entries, recoveries, passive_entries, bus_off_s}; null
//                          where there is no controller
#pragma once

#include <optional>
#include <string>

#include "hil/bus/can_link.hpp"
#include "hil/bus/transport.hpp"
#include "hil/controller_node/cycle_timing.hpp"
#include "hil/controller_node/node.hpp"

namespace hil::controller_node {

struct RunInfo {
  std::string version;
  std::string bus_uri;
  std::string params_file;
  bool fd = false;
  int spin_us = 0;
  bool spin_adaptive = false;
  std::string exit_reason;  ///< e.g. "SIGTERM"
  double wall_time_s = 0.0;
  const CycleTiming* timing = nullptr;                   ///< the loop's sampled timing (null: not reported)
  std::optional<bus::CanLinkInfo> link_start, link_end;  ///< SocketCAN: the driver's facts
  const bus::CanLinkMonitor* link_monitor = nullptr;     ///< a controller's state changes
};

[[nodiscard]] std::string report_json(const ControllerNode& node, const bus::TransportStats& transport,
                                      const RunInfo& info);
/// A few lines for stderr: cycles, state, and every non-zero rejection counter by name.
[[nodiscard]] std::string report_summary(const ControllerNode& node, const bus::TransportStats& transport,
                                         const RunInfo& info);
/// Writes `text` to `path` atomically. Throws std::runtime_error naming the path and the OS error.
void write_file_atomic(const std::string& path, const std::string& text);

}  // namespace hil::controller_node
