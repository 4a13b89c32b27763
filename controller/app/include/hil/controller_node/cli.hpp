// hil-controller's command line.
//
//   hil-controller --bus URI --node-id N --params FILE [--ground-station-node M] [--report FILE.json]
//                  [--fd] [--spin-us U] [--state-rate HZ] [--rt-priority N] [--cpu K] [--lock-memory]
//                  [--print-params] [--help] [--version]
//
// --print-params prints the parameter table (with the values of --params when given) and exits 0;
// otherwise --bus, --node-id and --params are required. Exit codes of the binary: 0 after SIGINT or
// SIGTERM (and for --help, --version, --print-params); 1 when the report cannot be written; 2 for bad
// arguments, a bad parameter file (the message names FILE:LINE:COLUMN and the key), or a bus that
// cannot be opened.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "hil/controller_node/node.hpp"
#include "hil/controller_node/realtime.hpp"

namespace hil::controller_node {

/// spin_us default: 0 (sleep at once), by measurement (docs/controller.md, hil-controller "Figures"): the
/// scheduler keeps the plant and the controller on one core, where spinning delays the peer.
inline constexpr int kDefaultControllerSpinUs = 0;

struct CliOptions {
  std::string bus;
  int node_id = 0;
  std::string params;
  std::optional<int> ground_station_node;
  std::string report;
  bool fd = false;
  int spin_us = kDefaultControllerSpinUs;
  bool spin_adaptive = false;   ///< BusOptions::spin_policy kAdaptive (true) or kFixed
  double state_rate_hz = 50.0;  ///< hil.interaction.State rate in sensor time; 0 = on changes only
  bool print_params = false;
  RealtimeOptions realtime;       ///< --rt-priority, --cpu, --lock-memory (realtime.hpp)
  std::vector<std::string> argv;  ///< the command line as given (RestartNode re-executes it)
};

struct CliResult {
  CliOptions options;
  std::optional<int> exit_code;  ///< set when the program should exit now (help, version, error)
};

/// Parses argv; prints help/version to stdout and errors to stderr.
[[nodiscard]] CliResult parse_cli(int argc, char** argv);

/// The node's options that follow from the command line (--node-id, --fd, --state-rate): what
/// run_controller gives ControllerNode.
[[nodiscard]] NodeOptions node_options(const CliOptions& options);

}  // namespace hil::controller_node
