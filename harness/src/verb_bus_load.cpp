// hil bus-load [--params P] [--world W | SCENARIO]: the worst-case bus utilisation of the vehicle-bus
// schedule of a configuration (bus_schedule.hpp): the plant's rates from the world (a world file, a
// scenario's world, or the defaults), the controller's from its parameters (a parameter file, with a
// scenario's controller overrides on top; or the defaults).
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <string>

#include "bus_schedule.hpp"
#include "hil/cli/conventions.hpp"
#include "hil/control/params_yaml.hpp"
#include "hil/dronecan/bus_load.hpp"
#include "hil/input/cli_numbers.hpp"
#include "hil/plant/world_file.hpp"
#include "scenario.hpp"
#include "verbs.hpp"

namespace hil::harness {
namespace {

struct BusLoadConfig {
  std::string params_file, world_file, scenario_file;
};

// The rates of the configuration the files give (defaults where none is given); `source` names the
// files. Throws the loaders' errors (file, line, key).
dronecan::VehicleRates configured_rates(const BusLoadConfig& c, std::string& source) {
  control::ParamValues params;
  if (!c.params_file.empty()) params = control::load_params_file(c.params_file);
  plant::World world;
  if (!c.world_file.empty()) world = plant::load_world_file(c.world_file);
  if (!c.scenario_file.empty()) {
    const Scenario sc = load_scenario(c.scenario_file);
    world = sc.world;
    if (c.params_file.empty()) {
      params = sc.params;
    } else {
      for (const auto& [key, value] : sc.param_overrides) params.set(*control::find_param(key), value);
    }
  }
  source.clear();
  for (const std::string* f : {&c.scenario_file, &c.world_file, &c.params_file})
    if (!f->empty()) source += (source.empty() ? "" : ", ") + *f;
  if (source.empty()) source = "defaults";
  return vehicle_rates(world, params);
}

// The table of `hil bus-load` and its budget line; true when over the budget.
bool print_load(const dronecan::LoadReport& r, const std::string& source, bool fd,
                const dronecan::BusTiming& timing) {
  std::printf("configuration: %s\n", source.c_str());
  std::printf("vehicle bus: %s, %.0f kbit/s", fd ? "CAN FD" : "classic CAN", timing.bitrate / 1e3);
  if (fd) std::printf(" (data phase %.0f kbit/s)", timing.data_rate() / 1e3);
  std::printf(", 29-bit IDs, worst-case bit stuffing; instrument bus not counted\n\n");
  std::printf("%-34s %4s %8s %9s %6s %13s %8s %7s\n", "message", "node", "rate/Hz", "payload/B", "frames",
              "bits/transfer", "kbit/s", "%");
  for (const auto& l : r.lines)
    std::printf("%-34.*s %4u %8.1f %9zu %6zu %13.1f %8.2f %7.3f\n",
                static_cast<int>(l.entry.type_name.size()), l.entry.type_name.data(),
                static_cast<unsigned>(l.entry.node_id), l.entry.rate_hz, l.entry.payload_bytes, l.frames,
                l.bits_per_transfer, l.bits_per_second / 1e3, 100 * l.utilisation);
  std::printf("%-34s %4s %8s %9s %6s %13s %8.2f %7.3f\n", "total", "", "", "", "", "",
              r.bits_per_second / 1e3, 100 * r.utilisation);
  const double margin = 100 * (dronecan::kVehicleBusBudget - r.utilisation);
  const bool over = r.utilisation > dronecan::kVehicleBusBudget;
  std::printf("\nbudget %.0f%%: %s by %.2f percentage points (%.2f of %.2f kbit/s)\n",
              100 * dronecan::kVehicleBusBudget, over ? "OVER" : "under", over ? -margin : margin,
              r.bits_per_second / 1e3, dronecan::kVehicleBusBudget * timing.bitrate / 1e3);
  return over;
}

}  // namespace

int verb_bus_load(int argc, char** argv) {
  CLI::App app{
      "Bus utilisation of the vehicle-bus message schedule of a configuration, counted with worst-case\n"
      "bit stuffing: the rates of the world (--world, or a scenario's) and of the controller's\n"
      "parameters (--params, and a scenario's controller overrides); the defaults where none is given.\n"
      "Exit 0 when it is under the 50% budget, 1 when over, 2 bad arguments or a bad file."};
  app.name("hil bus-load");
  BusLoadConfig c;
  uint32_t bitrate = 1'000'000;
  uint32_t data_bitrate = 0;
  bool fd = false;
  app.add_option("--bitrate", bitrate, "nominal bit rate [bit/s]")->check(CLI::Range(10'000U, 1'000'000U));
  app.add_flag("--fd", fd, "CAN FD transport (64-byte frames, no tail-array optimisation)");
  app.add_option("--data-bitrate", data_bitrate,
                 "CAN FD data-phase bit rate [bit/s] (default: the nominal rate)")
      ->check(CLI::Range(10'000U, 8'000'000U));
  app.add_option("--params", c.params_file,
                 "the controller's parameter file (nodes.*; default: the parameter table's defaults)");
  auto* world_opt = app.add_option("--world", c.world_file,
                                   "a plant world file (imu.rate_hz, mocap.rate_hz, esc.status_rate_hz; "
                                   "default: the world defaults)");
  app.add_option("SCENARIO", c.scenario_file, "a scenario: its world and its controller overrides")
      ->excludes(world_opt);
  hil::input::require_decimal_numbers(app);
  cli::add_conventions(app, "hil bus-load");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return cli::parse_error_exit(app, e);
  }
  if (data_bitrate != 0 && !fd) {
    spdlog::error("--data-bitrate needs --fd");
    return 2;
  }
  using namespace hil::dronecan;
  const Transport t = fd ? Transport::kFd : Transport::kClassic;
  const BusTiming timing{bitrate, data_bitrate};
  std::string source;
  VehicleRates rates;
  try {
    rates = configured_rates(c, source);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 2;
  }
  return print_load(compute_load(vehicle_schedule(rates, t), t, timing), source, fd, timing) ? 1 : 0;
}

}  // namespace hil::harness
