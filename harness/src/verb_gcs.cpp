// hil gcs: the operator's ground station (vehicle/gcs.hpp has the commands and the rules).
#include <fcntl.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "hil/cli/conventions.hpp"
#include "hil/input/cli_numbers.hpp"
#include "vehicle/gcs.hpp"
#include "verbs.hpp"

namespace hil::harness {

int verb_gcs(int argc, char** argv) {
  CLI::App app{
      "The operator's ground station: its own DroneCAN node (NodeStatus, GetNodeInfo) that sends "
      "hil.interaction.Command and shows the controller's hil.interaction.State.\n"
      "Commands (join several with 'then'): arm | disarm | hover X Y Z [--yaw R] | hold | "
      "force FX FY FZ | ramp FX FY FZ --over S | limit N | land | watch | wait S.\n"
      "Runs until Ctrl-C (or --duration), re-sending the current command as the heartbeat.",
      "hil gcs"};
  GcsOptions o;
  int node = o.node_id, ctl = o.controller;
  std::string clock = "wall";
  app.add_option("--bus", o.bus, "bus URI: can0, socketcan:can0, vcan0, simbus:NAME")->required();
  app.add_option("--node-id", node, "this station's node ID (the controller's nodes.ground_station)")
      ->check(CLI::Range(1, 127));
  app.add_option("--controller-node", ctl, "the controller's node ID")->check(CLI::Range(1, 127));
  app.add_option("--repeat-hz", o.repeat_hz,
                 "heartbeat: the current command re-sent at this rate (0 = never)")
      ->check(CLI::Range(0.0, 100.0));
  app.add_option("--script", o.script, "play the ground_station list of this world or scenario file");
  app.add_option("--script-dir", o.script_dir,
                 "resolve the script's relative paths against DIR, not its own folder (hil run's copy)");
  app.add_option("--clock", clock, "wall (CLOCK_MONOTONIC from the start) or bus (the ImuSample timestamps)")
      ->check(CLI::IsMember({"wall", "bus"}));
  app.add_option("--duration", o.duration_s, "stop after this long [s] (0 = until Ctrl-C)")
      ->check(CLI::Range(0.0, 1e6));
  app.add_option("--ready-fd", o.ready_fd, "write \"ready\\n\" to this descriptor once the bus is open");
  app.add_flag("--fd", o.fd, "send CAN FD frames");
  // "--yaw" and "--over" belong to commands: hand everything after the first command word to them.
  std::vector<std::string> own{argv[0]}, cmd;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool takes_value = a == "--bus" || a == "--node-id" || a == "--controller-node" ||
                             a == "--repeat-hz" || a == "--script" || a == "--script-dir" || a == "--clock" ||
                             a == "--duration" || a == "--ready-fd";
    if (!cmd.empty() || a.rfind("-", 0) != 0) {  // the first command word, and all after it
      cmd.push_back(a);
      continue;
    }
    own.push_back(a);
    if (takes_value && i + 1 < argc) own.push_back(argv[++i]);
  }
  std::vector<char*> own_argv;
  for (auto& s : own) own_argv.push_back(s.data());
  hil::input::require_decimal_numbers(app);
  cli::add_conventions(app, "hil gcs");
  try {
    app.parse(static_cast<int>(own_argv.size()), own_argv.data());
  } catch (const CLI::ParseError& e) {
    return cli::parse_error_exit(app, e);
  }
  o.node_id = static_cast<uint8_t>(node);
  o.controller = static_cast<uint8_t>(ctl);
  o.bus_clock = clock == "bus";
  if (!o.script.empty() && !cmd.empty()) {
    spdlog::error("--script and commands exclude each other");
    return 2;
  }
  if (o.script.empty() && cmd.empty()) {
    spdlog::error(
        "give a COMMAND (arm, disarm, hover, hold, force, ramp, limit, land, watch) or --script FILE (see "
        "--help)");
    return 2;
  }
  if (o.ready_fd >= 0 && fcntl(o.ready_fd, F_GETFD) < 0) {
    spdlog::error("--ready-fd {} is not open", o.ready_fd);
    return 2;
  }
  try {
    o.commands = parse_gcs_commands(cmd);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 2;
  }
  return run_gcs(o);
}

}  // namespace hil::harness
