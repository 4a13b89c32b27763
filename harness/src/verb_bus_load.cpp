// hil bus-load: the worst-case bus utilisation of the default vehicle-bus schedule.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>

#include "hil/cli/conventions.hpp"
#include "hil/dronecan/bus_load.hpp"
#include "hil/input/cli_numbers.hpp"
#include "verbs.hpp"

namespace hil::harness {

int verb_bus_load(int argc, char** argv) {
  CLI::App app{
      "Bus utilisation of the default vehicle-bus message schedule, counted with worst-case bit stuffing.\n"
      "Exit 0 when it is under the 50% budget, 1 when over."};
  app.name("hil bus-load");
  uint32_t bitrate = 1'000'000;
  uint32_t data_bitrate = 0;
  bool fd = false;
  app.add_option("--bitrate", bitrate, "nominal bit rate [bit/s]")->check(CLI::Range(10'000U, 1'000'000U));
  app.add_flag("--fd", fd, "CAN FD transport (64-byte frames, no tail-array optimisation)");
  app.add_option("--data-bitrate", data_bitrate,
                 "CAN FD data-phase bit rate [bit/s] (default: the nominal rate)")
      ->check(CLI::Range(10'000U, 8'000'000U));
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
  const auto schedule = default_vehicle_schedule(t);
  const LoadReport r = compute_load(schedule, t, timing);

  std::printf("vehicle bus: %s, %.0f kbit/s", fd ? "CAN FD" : "classic CAN", bitrate / 1e3);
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
  const double margin = 100 * (kVehicleBusBudget - r.utilisation);
  const bool over = r.utilisation > kVehicleBusBudget;
  std::printf("\nbudget %.0f%%: %s by %.2f percentage points (%.2f of %.2f kbit/s)\n",
              100 * kVehicleBusBudget, over ? "OVER" : "under", over ? -margin : margin,
              r.bits_per_second / 1e3, kVehicleBusBudget * bitrate / 1e3);
  return over ? 1 : 0;
}

}  // namespace hil::harness
