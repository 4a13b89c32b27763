// hil preflight --bus URI [--timeout S]: lists the nodes on a vehicle bus and checks what the
// controller needs (vehicle/preflight.hpp). Exit 0 ready, 1 something is missing or unhealthy (named),
// 2 bad arguments or a bus that cannot be opened.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <exception>

#include "bus_schedule.hpp"
#include "hil/cli/conventions.hpp"
#include "hil/control/params_yaml.hpp"
#include "hil/input/cli_numbers.hpp"
#include "vehicle/preflight.hpp"
#include "verbs.hpp"

namespace hil::harness {
namespace {

// What the configuration should put on the bus: the schedule of the controller's parameters and the
// nodes of `o`, at the default sensor rates (`hil bus-load --params`), as a fraction of o.timing.
double configured_utilisation(const PreflightOptions& o, const control::ParamValues& v) {
  dronecan::VehicleRates rates = vehicle_rates(plant::World{}, v);
  rates.controller = o.controller;
  rates.ground_station = o.ground_station;
  rates.imu = o.imu;
  rates.mocap = o.mocap;
  rates.esc_first = o.esc_base;
  const dronecan::Transport t = o.fd ? dronecan::Transport::kFd : dronecan::Transport::kClassic;
  return dronecan::compute_load(dronecan::vehicle_schedule(rates, t), t, o.timing).utilisation;
}

}  // namespace

int verb_preflight(int argc, char** argv) {
  CLI::App app{
      "List every node on a vehicle bus (NodeStatus, GetNodeInfo) and check that each node the "
      "controller needs is present, healthy (OK) and OPERATIONAL, by the rule the controller "
      "applies before it arms; report bus load and CAN errors. Exit 0 ready, 1 not ready, 2 bad "
      "arguments.",
      "hil preflight"};
  PreflightOptions o;
  double timeout_s = 3.0, budget_pct = 100 * o.load_budget;
  int64_t bitrate = o.timing.bitrate, data_bitrate = 0;
  int controller = o.controller, gs = o.ground_station, imu = o.imu, mocap = o.mocap, esc = o.esc_base,
      own = o.own_node_id;
  std::string params;
  app.add_option("--bus", o.bus, "bus URI: can0, socketcan:can0, vcan0, simbus:NAME")->required();
  app.add_option("--timeout", timeout_s, "how long to listen [s] (NodeStatus comes at 1 Hz)")
      ->check(CLI::Range(0.5, 600.0));
  app.add_option("--bitrate", bitrate, "nominal bit rate for the load figure [bit/s]")
      ->check(CLI::Range(10000, 1000000));
  app.add_option("--data-bitrate", data_bitrate, "CAN FD data bit rate [bit/s] (0 = nominal)")
      ->check(CLI::Range(0, 16000000));
  app.add_flag("--fd", o.fd, "receive CAN FD frames too");
  app.add_option("--budget", budget_pct, "bus load budget [% of the bit rate]")
      ->check(CLI::Range(1.0, 100.0));
  app.add_option("--params", params,
                 "the controller's parameter file: take nodes.* and fs.node_status_timeout / fs.esc_timeout "
                 "from it (flags below override)");
  app.add_option("--controller-node", controller, "controller node ID")->check(CLI::Range(1, 127));
  app.add_option("--gs-node", gs, "ground station node ID")->check(CLI::Range(1, 127));
  app.add_option("--imu-node", imu, "IMU node ID")->check(CLI::Range(1, 127));
  app.add_option("--mocap-node", mocap, "mocap bridge node ID")->check(CLI::Range(1, 127));
  app.add_option("--esc-base", esc, "node ID of ESC 0 (ESC i = base + i)")->check(CLI::Range(1, 124));
  app.add_option("--node-id", own, "preflight's own node ID (for its GetNodeInfo requests)")
      ->check(CLI::Range(1, 127));
  hil::input::require_decimal_numbers(app);
  cli::add_conventions(app, "hil preflight");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return cli::parse_error_exit(app, e);
  }
  control::ParamValues v;  // the defaults without --params
  if (!params.empty()) {
    try {
      v = control::load_params_file(params);
      auto i = [&](control::ParamId id) { return static_cast<int>(std::lround(v.get(id))); };
      auto us = [&](control::ParamId id) { return static_cast<int64_t>(std::llround(v.get(id) * 1e6)); };
      if (app.count("--gs-node") == 0) gs = i(control::ParamId::nodes_gs);
      if (app.count("--imu-node") == 0) imu = i(control::ParamId::nodes_imu);
      if (app.count("--mocap-node") == 0) mocap = i(control::ParamId::nodes_mocap);
      if (app.count("--esc-base") == 0) esc = i(control::ParamId::nodes_esc_base);
      o.node_status_timeout_us = us(control::ParamId::fs_node_timeout);
      o.esc_status_timeout_us = us(control::ParamId::fs_esc_timeout);
    } catch (const std::exception& e) {
      spdlog::error("{}", e.what());
      return 2;
    }
  }
  o.listen_us = static_cast<int64_t>(std::llround(timeout_s * 1e6));
  o.timing.bitrate = static_cast<uint32_t>(bitrate);
  o.timing.data_bitrate = static_cast<uint32_t>(data_bitrate);
  o.load_budget = budget_pct / 100.0;
  o.controller = static_cast<uint8_t>(controller);
  o.ground_station = static_cast<uint8_t>(gs);
  o.imu = static_cast<uint8_t>(imu);
  o.mocap = static_cast<uint8_t>(mocap);
  o.esc_base = static_cast<uint8_t>(esc);
  o.own_node_id = static_cast<uint8_t>(own);
  o.schedule_utilisation = configured_utilisation(o, v);
  PreflightResult r;
  try {
    r = run_preflight(o);
  } catch (const std::exception& e) {
    spdlog::error("cannot open bus '{}': {}", o.bus.c_str(), e.what());
    return 2;
  }
  std::fputs(preflight_report(o, r).c_str(), stdout);
  return r.ok() ? 0 : 1;
}

}  // namespace hil::harness
