// The hil-controller process: parameters, bus, signals, the event loop, the exit report.
//
// Event loop (one thread, one bus endpoint):
//   receive a frame -> ControllerNode::on_frame -> send the frames it returns, in order.
// The wall clock (CLOCK_MONOTONIC) is read once after each completed transfer has been answered (the
// reply is already on the bus; at least every 32 frames) and on receive timeouts; it drives only the
// NodeStatus heartbeat: one NodeStatus at start-up, then 1 Hz while no IMU sample has arrived for 1 s. The
// control path never reads it. Receive waits are bounded (100 ms) so that a signal arriving just before a
// wait is seen within that bound. SIGINT/SIGTERM: one zero RawCommand (disarm), the counter summary on
// stderr, the report
// (--report, atomic), exit 0.
#pragma once

namespace hil::controller_node {

struct CliOptions;

/// Runs the controller until SIGINT/SIGTERM; returns the process exit code (see cli.hpp).
[[nodiscard]] int run_controller(const CliOptions& options);

/// main(): parse_cli + run_controller.
[[nodiscard]] int controller_main(int argc, char** argv);

}  // namespace hil::controller_node
