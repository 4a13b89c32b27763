#include "hil/controller_node/cli.hpp"

#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cmath>

#include "hil/cli/conventions.hpp"
#include "hil/input/cli_numbers.hpp"

namespace hil::controller_node {

CliResult parse_cli(int argc, char** argv) {
  CliResult r;
  CliOptions& o = r.options;
  CLI::App app{
      "hil-controller: the vehicle's DroneCAN controller node (the paper's modified impedance control)",
      "hil-controller"};
  o.argv.assign(argv, argv + argc);
  app.add_option("--bus", o.bus, "bus URI: simbus:NAME, socketcan:IFNAME or an interface name (vcan0, can0)");
  app.add_option("--node-id", o.node_id, "this node's DroneCAN node ID")->check(CLI::Range(1, 127));
  app.add_option("--params", o.params, "controller parameter file (YAML; --print-params lists the keys)");
  app.add_option("--ground-station-node", o.ground_station_node,
                 "node ID of the only accepted command source (overrides nodes.ground_station)")
      ->check(CLI::Range(1, 127));
  app.add_option("--report", o.report, "write the counters as JSON to this file at exit (atomically)");
  app.add_flag("--fd", o.fd,
               "CAN FD: send FD frames (one frame per transfer) and accept FD and classic frames");
  app.add_option("--spin-us", o.spin_us, "simbus: busy-wait this long before sleeping in receive [us]")
      ->check(CLI::Range(0, 1'000'000));
  app.add_option("--spin-adaptive", o.spin_adaptive,
                 "simbus: spin only while the peer runs on another CPU, about as long as recent waits "
                 "(true/false)");
  app.add_option("--state-rate", o.state_rate_hz,
                 "hil.interaction.State rate in sensor time [Hz] (also sent on every mode/failsafe change); "
                 "0 = on changes only")
      ->check(CLI::Range(0.0, 1000.0));
  app.add_option("--rt-priority", o.realtime.rt_priority,
                 "run SCHED_FIFO at this priority (1..99; needs CAP_SYS_NICE or RLIMIT_RTPRIO)");
  app.add_option("--cpu", o.realtime.cpu, "pin the process to this CPU (sched_setaffinity)");
  app.add_flag("--lock-memory", o.realtime.lock_memory,
               "mlockall(MCL_CURRENT | MCL_FUTURE); a warning if RLIMIT_MEMLOCK forbids it");
  app.add_flag("--print-params", o.print_params,
               "print the parameter table (key, unit, default, range, meaning) and exit");
  hil::input::require_decimal_numbers(app);
  cli::add_conventions(app, "hil-controller");  // --version, -q/-v, defaults in --help
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    r.exit_code = cli::parse_error_exit(app, e);  // 0 for --help/--version, else 2
    return r;
  }
  if (!o.print_params) {
    std::string missing;
    if (o.bus.empty()) missing += " --bus";
    if (o.node_id == 0) missing += " --node-id";
    if (o.params.empty()) missing += " --params";
    if (!missing.empty()) {
      spdlog::error("missing required option(s):{} (see --help)", missing);
      r.exit_code = 2;
    }
  }
  return r;
}

NodeOptions node_options(const CliOptions& o) {
  NodeOptions n;
  n.node_id = static_cast<uint8_t>(o.node_id);
  n.transport = o.fd ? dronecan::Transport::kFd : dronecan::Transport::kClassic;
  n.state_period_us = o.state_rate_hz > 0 ? std::llround(1e6 / o.state_rate_hz) : 0;
  return n;
}

}  // namespace hil::controller_node
